/*
 * tune_poly.c - polynomial arithmetic and complex evaluation (tune_poly.h).
 *
 * Invariants
 *  - Every result is normalised (tune_poly_set's trimming) before return.
 *  - Outputs are computed into a temporary and copied last, so an output
 *    may alias an input and a failing call leaves it untouched.
 */
#include <string.h>

#include "tools/rigtune/tune_poly.h"

int tune_poly_set(struct tune_poly *p, const double *c, int n)
{
	if (n < 1)
		return -1;
	int first = 0;
	while (first < n - 1 && c[first] == 0.0)
		first++;
	const int deg = n - 1 - first;
	if (deg > TUNE_POLY_MAXDEG)
		return -1;
	p->deg = deg;
	memmove(p->c, c + first, (size_t)(deg + 1) * sizeof c[0]);
	return 0;
}

void tune_poly_const(struct tune_poly *p, double v)
{
	p->deg = 0;
	p->c[0] = v;
}

void tune_poly_linear(struct tune_poly *p, double a)
{
	p->deg = 1;
	p->c[0] = 1.0;
	p->c[1] = a;
}

bool tune_poly_is_zero(const struct tune_poly *p)
{
	return p->deg == 0 && p->c[0] == 0.0;
}

int tune_poly_mul(const struct tune_poly *a, const struct tune_poly *b, struct tune_poly *out)
{
	if (tune_poly_is_zero(a) || tune_poly_is_zero(b)) {
		tune_poly_const(out, 0.0);
		return 0;
	}
	const int deg = a->deg + b->deg;
	if (deg > TUNE_POLY_MAXDEG)
		return -1;
	double t[TUNE_POLY_MAXDEG + 1] = { 0 };
	for (int i = 0; i <= a->deg; i++)
		for (int j = 0; j <= b->deg; j++)
			t[i + j] += a->c[i] * b->c[j];
	return tune_poly_set(out, t, deg + 1);
}

int tune_poly_add_scaled(const struct tune_poly *a, double k, const struct tune_poly *b,
			 struct tune_poly *out)
{
	const int deg = a->deg > b->deg ? a->deg : b->deg;
	double t[TUNE_POLY_MAXDEG + 1] = { 0 };
	/* align at the constant term */
	for (int i = 0; i <= a->deg; i++)
		t[deg - a->deg + i] += a->c[i];
	for (int i = 0; i <= b->deg; i++)
		t[deg - b->deg + i] += k * b->c[i];
	return tune_poly_set(out, t, deg + 1);
}

void tune_poly_scale(struct tune_poly *p, double k)
{
	for (int i = 0; i <= p->deg; i++)
		p->c[i] *= k;
	if (k == 0.0)
		tune_poly_const(p, 0.0);
}

int tune_poly_zero_roots(const struct tune_poly *p)
{
	if (tune_poly_is_zero(p))
		return 0;
	int m = 0;
	while (m < p->deg && p->c[p->deg - m] == 0.0)
		m++;
	return m;
}

void tune_poly_drop_zero_roots(struct tune_poly *p, int m)
{
	if (m <= 0 || m > p->deg)
		return;
	p->deg -= m;
}

double complex tune_poly_eval(const struct tune_poly *p, double complex s)
{
	double complex acc = p->c[0];
	for (int i = 1; i <= p->deg; i++)
		acc = acc * s + p->c[i];
	return acc;
}

/* sum c[k] z^k for k = 0..deg (the polynomial read backwards): p(s) =
 * s^deg * rev(1/s). */
static double complex eval_reversed(const struct tune_poly *p, double complex z)
{
	double complex acc = p->c[p->deg];
	for (int i = p->deg - 1; i >= 0; i--)
		acc = acc * z + p->c[i];
	return acc;
}

double complex tune_rat_eval(const struct tune_poly *num, const struct tune_poly *den,
			     double complex s)
{
	if (cabs(s) <= 1.0)
		return tune_poly_eval(num, s) / tune_poly_eval(den, s);
	const double complex z = 1.0 / s;
	double complex r = eval_reversed(num, z) / eval_reversed(den, z);
	/* times s^(deg num - deg den) */
	int e = num->deg - den->deg;
	const double complex f = e >= 0 ? s : z;
	for (e = e < 0 ? -e : e; e > 0; e--)
		r *= f;
	return r;
}
