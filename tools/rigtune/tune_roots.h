/*
 * tune_roots.h - all complex roots of a real polynomial (GSL's
 * gsl_poly_complex_solve: eigenvalues of the balanced companion matrix),
 * with the conditioning helps a characteristic polynomial of degree 20-40
 * needs.
 *
 * Invariants
 *  - Roots at s = 0 (trailing zero coefficients) are returned exactly as 0,
 *    not left to the eigenvalue solver.
 *  - The variable is scaled, s = w z with w the geometric mean root size
 *    |c[deg]/c[0]|^(1/deg), so the coefficients handed to GSL are balanced;
 *    each root is then refined by up to three Newton steps on the original
 *    polynomial (a step is kept only if it lowers |p|).
 *  - Roots are sorted by decreasing real part, ties by decreasing
 *    imaginary part: roots[0] is the rightmost.
 */
#ifndef RTRIG_RIGTUNE_TUNE_ROOTS_H
#define RTRIG_RIGTUNE_TUNE_ROOTS_H

#include <complex.h>

#include "tools/rigtune/tune_poly.h"

/* Writes p->deg roots to roots[] (room for TUNE_POLY_MAXDEG). Returns the
 * number of roots (p->deg), or -1 for the zero polynomial or when the
 * solver fails. */
int tune_poly_roots(const struct tune_poly *p, double complex *roots);

/* Sorts n complex numbers by decreasing real part (then imaginary part). */
void tune_roots_sort(double complex *z, int n);

#endif
