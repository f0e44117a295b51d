/*
 * tune_poly.h - real polynomials in s and their evaluation at complex s:
 * the arithmetic under every transfer function rigtune handles.
 *
 * A polynomial is stored with its coefficients in descending powers, the
 * convention of `rigtune margins --num/--den` and of MATLAB:
 *     p(s) = c[0] s^deg + c[1] s^(deg-1) + ... + c[deg]
 *
 * Invariants
 *  - Fixed storage (no allocation): deg <= TUNE_POLY_MAXDEG; operations that
 *    would exceed it fail and leave the output untouched.
 *  - Normalised: c[0] != 0 unless the polynomial is the zero polynomial,
 *    which is stored as deg 0, c[0] = 0.
 *  - Evaluation is Horner in s for |s| <= 1 and Horner in 1/s beyond, so a
 *    rational function evaluated through tune_rat_eval() neither overflows
 *    nor loses its leading behaviour at large |s|.
 */
#ifndef RTRIG_RIGTUNE_TUNE_POLY_H
#define RTRIG_RIGTUNE_TUNE_POLY_H

#include <complex.h>
#include <stdbool.h>

#define TUNE_POLY_MAXDEG 64

struct tune_poly {
	int deg;
	double c[TUNE_POLY_MAXDEG + 1];
};

/* p from n >= 1 coefficients (descending), leading zeros dropped. 0, or -1
 * when the degree after trimming exceeds TUNE_POLY_MAXDEG or n < 1. */
int tune_poly_set(struct tune_poly *p, const double *c, int n);

/* The constant polynomial v. */
void tune_poly_const(struct tune_poly *p, double v);

/* s + a (a first-order factor). */
void tune_poly_linear(struct tune_poly *p, double a);

bool tune_poly_is_zero(const struct tune_poly *p);

/* out = a * b (out may be a or b). 0 or -1 on degree overflow. */
int tune_poly_mul(const struct tune_poly *a, const struct tune_poly *b, struct tune_poly *out);

/* out = a + k b (out may be a or b). 0 or -1 on degree overflow. */
int tune_poly_add_scaled(const struct tune_poly *a, double k, const struct tune_poly *b,
			 struct tune_poly *out);

/* p *= k. */
void tune_poly_scale(struct tune_poly *p, double k);

/* Multiplicity of the root at s = 0 (trailing zero coefficients); the
 * zero polynomial reports 0. */
int tune_poly_zero_roots(const struct tune_poly *p);

/* Divides p by s^m (m <= tune_poly_zero_roots(p)). */
void tune_poly_drop_zero_roots(struct tune_poly *p, int m);

/* p(s) by Horner's rule. */
double complex tune_poly_eval(const struct tune_poly *p, double complex s);

/* num(s) / den(s), evaluated in 1/s when |s| > 1 (no overflow at large |s|).
 * den(s) = 0 gives an infinite or NaN value, as the division does. */
double complex tune_rat_eval(const struct tune_poly *num, const struct tune_poly *den,
			     double complex s);

#endif
