/*
 * tune_roots.c - polynomial roots through GSL (tune_roots.h).
 *
 * Invariants
 *  - GSL's default error handler (which aborts) is switched off around the
 *    solver and restored after it; the status is checked and the workspace
 *    always freed. Not thread-safe (rigtune is single-threaded).
 *  - Degrees 1 and 2 are solved in closed form (cancellation-free
 *    quadratic), so the common cases do not depend on the eigen-solver.
 */
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_poly.h>

#include "tools/rigtune/tune_roots.h"

static int cmp_root(const void *a, const void *b)
{
	const double complex x = *(const double complex *)a, y = *(const double complex *)b;
	if (creal(x) != creal(y))
		return creal(x) > creal(y) ? -1 : 1;
	if (cimag(x) != cimag(y))
		return cimag(x) > cimag(y) ? -1 : 1;
	return 0;
}

void tune_roots_sort(double complex *z, int n)
{
	if (n > 1)
		qsort(z, (size_t)n, sizeof z[0], cmp_root);
}

/* Up to three Newton steps on p, each kept only when |p| decreases. */
static double complex polish(const struct tune_poly *p, double complex z)
{
	double complex pz = tune_poly_eval(p, z);
	for (int it = 0; it < 3 && pz != 0.0; it++) {
		double complex d = 0.0, v = p->c[0];
		for (int i = 1; i <= p->deg; i++) {
			d = d * z + v;
			v = v * z + p->c[i];
		}
		if (d == 0.0)
			break;
		const double complex zn = z - v / d;
		const double complex pn = tune_poly_eval(p, zn);
		if (!(cabs(pn) < cabs(pz)))
			break;
		z = zn;
		pz = pn;
	}
	return z;
}

static void quadratic(double a, double b, double c, double complex *r)
{
	const double disc = b * b - 4.0 * a * c;
	if (disc < 0.0) {
		const double re = -b / (2.0 * a), im = sqrt(-disc) / (2.0 * a);
		r[0] = CMPLX(re, im);
		r[1] = CMPLX(re, -im);
		return;
	}
	const double q = -0.5 * (b + copysign(sqrt(disc), b));
	r[0] = q / a;
	r[1] = q != 0.0 ? c / q : 0.0;
}

static int solve_scaled(const struct tune_poly *q, double complex *roots)
{
	const int m = q->deg;
	double w = pow(fabs(q->c[m] / q->c[0]), 1.0 / m);
	if (!(w > 0.0) || !isfinite(w))
		w = 1.0;
	/* ascending coefficients of q(w z) / max */
	double a[TUNE_POLY_MAXDEG + 1], z[2 * TUNE_POLY_MAXDEG], amax = 0.0, wp = 1.0;
	for (int j = 0; j <= m; j++) {
		a[j] = q->c[m - j] * wp;
		wp *= w;
		if (fabs(a[j]) > amax)
			amax = fabs(a[j]);
	}
	for (int j = 0; j <= m; j++)
		a[j] /= amax;
	gsl_poly_complex_workspace *ws = gsl_poly_complex_workspace_alloc((size_t)m + 1);
	if (!ws)
		return -1;
	gsl_error_handler_t *old = gsl_set_error_handler_off();
	const int st = gsl_poly_complex_solve(a, (size_t)m + 1, ws, z);
	gsl_set_error_handler(old);
	gsl_poly_complex_workspace_free(ws);
	if (st != GSL_SUCCESS)
		return -1;
	for (int i = 0; i < m; i++)
		roots[i] = polish(q, CMPLX(z[2 * i] * w, z[2 * i + 1] * w));
	return m;
}

int tune_poly_roots(const struct tune_poly *p, double complex *roots)
{
	if (tune_poly_is_zero(p))
		return -1;
	struct tune_poly q = *p;
	const int nz = tune_poly_zero_roots(&q);
	tune_poly_drop_zero_roots(&q, nz);
	for (int i = 0; i < nz; i++)
		roots[i] = 0.0;
	double complex *r = roots + nz;
	if (q.deg == 1) {
		r[0] = -q.c[1] / q.c[0];
	} else if (q.deg == 2) {
		quadratic(q.c[0], q.c[1], q.c[2], r);
	} else if (q.deg > 2) {
		if (solve_scaled(&q, r) < 0)
			return -1;
	}
	tune_roots_sort(roots, p->deg);
	return p->deg;
}
