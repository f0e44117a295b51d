/*
 * tune_pade.c - Padé approximants of e^(-tau s) and of the ZOH (tune_pade.h).
 *
 * Invariants
 *  - The coefficients come from the recurrence c_0 = 1,
 *    c_(k+1) = c_k (n - k) / ((2n - k)(k + 1)), exact in rational terms and
 *    free of factorial overflow for every n <= TUNE_PADE_MAXN.
 *  - Polynomials are built in descending powers, scaled so that the
 *    constant term of the denominator is 1.
 */
#include <complex.h>
#include <math.h>

#include "tools/rigtune/tune_pade.h"

static void pade_coeffs(int n, double c[TUNE_PADE_MAXN + 1])
{
	c[0] = 1.0;
	for (int k = 0; k < n; k++)
		c[k + 1] = c[k] * (double)(n - k) / ((double)(2 * n - k) * (double)(k + 1));
}

int tune_pade_delay(double tau_s, int n, struct tune_poly *num, struct tune_poly *den)
{
	if (n < 1 || n > TUNE_PADE_MAXN || !(tau_s >= 0.0))
		return -1;
	if (tau_s == 0.0) {
		tune_poly_const(num, 1.0);
		tune_poly_const(den, 1.0);
		return 0;
	}
	double c[TUNE_PADE_MAXN + 1], p[TUNE_PADE_MAXN + 1], q[TUNE_PADE_MAXN + 1];
	pade_coeffs(n, c);
	double tk = 1.0; /* tau^k */
	for (int k = 0; k <= n; k++) {
		/* descending: power k sits at index n - k */
		q[n - k] = c[k] * tk;
		p[n - k] = (k % 2 ? -1.0 : 1.0) * c[k] * tk;
		tk *= tau_s;
	}
	if (tune_poly_set(num, p, n + 1) < 0 || tune_poly_set(den, q, n + 1) < 0)
		return -1;
	return 0;
}

int tune_pade_zoh(double t_s, int n, struct tune_poly *num, struct tune_poly *den)
{
	if (n < 1 || n > TUNE_PADE_MAXN || !(t_s >= 0.0))
		return -1;
	if (t_s == 0.0) {
		tune_poly_const(num, 1.0);
		tune_poly_const(den, 1.0);
		return 0;
	}
	double c[TUNE_PADE_MAXN + 1], q[TUNE_PADE_MAXN + 1], z[TUNE_PADE_MAXN];
	pade_coeffs(n, c);
	/* (Q - P) / (T s) = 2 sum_{k odd} c_k T^(k-1) s^(k-1): degree n-1 at most */
	const int dn = n - 1;
	for (int i = 0; i <= dn; i++)
		z[i] = 0.0;
	double tk = 1.0;
	for (int k = 0; k <= n; k++) {
		q[n - k] = c[k] * tk;
		if (k % 2)
			z[dn - (k - 1)] = 2.0 * c[k] * tk / t_s;
		tk *= t_s;
	}
	if (tune_poly_set(num, z, dn + 1) < 0 || tune_poly_set(den, q, n + 1) < 0)
		return -1;
	return 0;
}

double tune_pade_error(int n, double x)
{
	struct tune_poly p, q;
	if (tune_pade_delay(1.0, n, &p, &q) < 0)
		return NAN;
	const double complex jx = CMPLX(0.0, x);
	return cabs(cexp(-jx) - tune_poly_eval(&p, jx) / tune_poly_eval(&q, jx));
}

double tune_pade_error_coeff(int n)
{
	/* (n!)^2 / ((2n)! (2n+1)!) as a running product */
	double r = 1.0;
	for (int k = 1; k <= n; k++)
		r *= (double)k / (double)(n + k); /* n! / (2n)! * n! */
	for (int k = 1; k <= 2 * n + 1; k++)
		r /= (double)k;
	return r;
}

int tune_pade_order(double x_max, double tol, int nmin)
{
	if (nmin < 1)
		nmin = 1;
	for (int n = nmin; n <= TUNE_PADE_MAXN; n++)
		if (tune_pade_error(n, x_max) <= tol)
			return n;
	return TUNE_PADE_MAXN;
}
