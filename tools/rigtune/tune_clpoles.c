/*
 * tune_clpoles.c - closed-loop poles: Padé characteristic polynomial,
 * roots, exact refinement (tune_clpoles.h).
 *
 * Invariants
 *  - The Padé loop is num_p/den_p; its characteristic polynomial is
 *    den_p + k num_p (degree checked against TUNE_POLY_MAXDEG).
 *  - Newton's derivative is a central difference of the analytic
 *    characteristic function, step 1e-6 (1 + |s|): accurate to ~1e-10
 *    relative, far below the convergence test's needs.
 *  - Convergence: a step below 1e-11 (1 + |s|), or |F| at its rounding
 *    floor (64 eps times the size of its terms), where a multiple root's
 *    linear convergence ends.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>

#include "tools/rigtune/tune_clpoles.h"
#include "tools/rigtune/tune_roots.h"

/* Size of the terms of the characteristic function at s: the scale of its
 * rounding error. */
static double charfn_scale(const struct tune_tf *tf, double k, double complex s)
{
	struct tune_poly an = tf->num, ad = tf->den;
	for (int i = 0; i <= an.deg; i++)
		an.c[i] = fabs(an.c[i]);
	for (int i = 0; i <= ad.deg; i++)
		ad.c[i] = fabs(ad.c[i]);
	const double r = cabs(s);
	const double loop = cabs(tune_tf_charfn(tf, k, s) - tune_poly_eval(&tf->den, s)) /
			    fmax(cabs(tune_poly_eval(&tf->num, s)), 1e-300);
	return creal(tune_poly_eval(&ad, r)) + creal(tune_poly_eval(&an, r)) * loop;
}

bool tune_clpoles_polish(const struct tune_tf *tf, double k, double complex s0, double complex *s)
{
	double complex z = s0;
	for (int it = 0; it < 50; it++) {
		const double h = 1e-6 * (1.0 + cabs(z));
		const double complex f = tune_tf_charfn(tf, k, z);
		if (cabs(f) <= 64.0 * DBL_EPSILON * charfn_scale(tf, k, z))
			goto converged; /* at the rounding floor (multiple roots stop here) */
		const double complex d =
			(tune_tf_charfn(tf, k, z + h) - tune_tf_charfn(tf, k, z - h)) / (2.0 * h);
		if (!(cabs(d) > 0.0) || !isfinite(cabs(f)))
			return false;
		const double complex step = f / d;
		z -= step;
		if (!isfinite(creal(z)) || !isfinite(cimag(z)) ||
		    cabs(z - s0) > 0.5 * (1.0 + cabs(s0)))
			return false;
		if (cabs(step) <= 1e-11 * (1.0 + cabs(z)))
			goto converged;
	}
	return false;
converged:
	if (cimag(s0) == 0.0)
		z = creal(z); /* a real root stays real */
	*s = z;
	return true;
}

static double w_interest(const struct tune_tf *tf)
{
	double complex r[TUNE_POLY_MAXDEG];
	double w = 0.0;
	const int n = tune_poly_roots(&tf->den, r);
	for (int i = 0; i < n; i++)
		w = fmax(w, 2.0 * cabs(r[i]));
	const double tau = tune_tf_delay_total(tf);
	if (tau > 0.0)
		w = fmax(w, 8.0 / tau);
	if (tf->zoh_s > 0.0)
		w = fmax(w, 8.0 / tf->zoh_s);
	return w > 0.0 ? w : 1.0;
}

/* Merges poles within 1e-7 (1 + |s|) of one another (keeping exact ones). */
static void merge(struct tune_clpoles *o)
{
	int u = 0;
	for (int i = 0; i < o->n; i++) {
		int j = 0;
		while (j < u && cabs(o->pole[j] - o->pole[i]) > 1e-7 * (1.0 + cabs(o->pole[i])))
			j++;
		if (j < u && o->exact[i] && o->exact[j])
			continue; /* two Padé roots polished onto one pole */
		o->pole[u] = o->pole[i];
		o->exact[u] = o->exact[i];
		u++;
	}
	o->n = u;
}

static void sort_poles(struct tune_clpoles *o)
{
	for (int i = 1; i < o->n; i++)
		for (int j = i; j > 0; j--) {
			const double complex a = o->pole[j - 1], b = o->pole[j];
			if (creal(b) < creal(a) || (creal(b) == creal(a) && cimag(b) <= cimag(a)))
				break;
			o->pole[j - 1] = b;
			o->pole[j] = a;
			const bool t = o->exact[j - 1];
			o->exact[j - 1] = o->exact[j];
			o->exact[j] = t;
		}
}

int tune_clpoles_compute(const struct tune_tf *tf, double k, struct tune_clpoles *out,
			 char err[TUNE_ERR_MAX])
{
	*out = (struct tune_clpoles){ 0 };
	out->w_max_rad_s = w_interest(tf);
	tune_tf_pade_orders(tf, out->w_max_rad_s, 1e-2, 2, &out->ord);
	struct tune_tf p;
	struct tune_poly cp;
	if (tune_tf_pade(tf, &out->ord, &p) < 0 ||
	    tune_poly_add_scaled(&p.den, k, &p.num, &cp) < 0) {
		snprintf(err, TUNE_ERR_MAX, "the Padé characteristic polynomial exceeds degree %d",
			 TUNE_POLY_MAXDEG);
		return -1;
	}
	out->degree = cp.deg;
	if (cp.deg == 0) {
		out->abscissa_s = out->pade_abscissa_s = -INFINITY;
		return 0;
	}
	double complex r[TUNE_POLY_MAXDEG];
	const int n = tune_poly_roots(&cp, r);
	if (n < 0) {
		snprintf(err, TUNE_ERR_MAX, "the characteristic polynomial's roots were not found");
		return -1;
	}
	out->n = n;
	out->pade_abscissa_s = creal(r[0]);
	const bool exact_model = tf->zoh_s == 0.0 && tune_tf_delay_total(tf) == 0.0;
	for (int i = 0; i < n; i++) {
		double complex s = r[i];
		out->exact[i] = exact_model || tune_clpoles_polish(tf, k, r[i], &s);
		out->pole[i] = out->exact[i] ? s : r[i];
	}
	out->uncertain = !out->exact[0];
	merge(out);
	sort_poles(out);
	out->abscissa_s = -INFINITY;
	for (int i = 0; i < out->n; i++) {
		if (out->exact[i] && creal(out->pole[i]) > out->abscissa_s)
			out->abscissa_s = creal(out->pole[i]);
		out->n_rhp += creal(out->pole[i]) > 0.0;
	}
	if (!isfinite(out->abscissa_s))
		out->abscissa_s = out->pade_abscissa_s;
	return 0;
}
