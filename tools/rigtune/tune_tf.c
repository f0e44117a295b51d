/*
 * tune_tf.c - exact evaluation, Padé approximation and parsing of loop
 * transfer functions (tune_tf.h).
 *
 * Invariants
 *  - The hold is evaluated as (1 - e^(-z))/z with z = T s, switching to its
 *    Taylor series for |z| < 1e-3 (no cancellation near s = 0).
 *  - Parsing accepts only finite numbers and rejects trailing garbage.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/rigtune/tune_pade.h"
#include "tools/rigtune/tune_tf.h"

void tune_tf_rational(struct tune_tf *tf, const struct tune_poly *num, const struct tune_poly *den)
{
	tf->num = *num;
	tf->den = *den;
	tf->zoh_s = 0.0;
	for (int i = 0; i < TUNE_TF_NDELAY; i++)
		tf->delay_s[i] = 0.0;
}

double tune_tf_delay_total(const struct tune_tf *tf)
{
	double t = 0.0;
	for (int i = 0; i < TUNE_TF_NDELAY; i++)
		t += tf->delay_s[i];
	return t;
}

int tune_tf_rel_degree(const struct tune_tf *tf)
{
	return tf->den.deg - tf->num.deg + (tf->zoh_s > 0.0 ? 1 : 0);
}

int tune_tf_check(const struct tune_tf *tf, char err[TUNE_ERR_MAX])
{
	if (tune_poly_is_zero(&tf->den)) {
		snprintf(err, TUNE_ERR_MAX, "the denominator is zero");
		return -1;
	}
	for (int i = 0; i <= tf->num.deg; i++)
		if (!isfinite(tf->num.c[i]))
			goto nonfinite;
	for (int i = 0; i <= tf->den.deg; i++)
		if (!isfinite(tf->den.c[i]))
			goto nonfinite;
	if (!(tf->zoh_s >= 0.0) || !isfinite(tf->zoh_s))
		goto nonfinite;
	for (int i = 0; i < TUNE_TF_NDELAY; i++)
		if (!(tf->delay_s[i] >= 0.0) || !isfinite(tf->delay_s[i]))
			goto nonfinite;
	const int r = tune_tf_rel_degree(tf);
	const int need = (tf->zoh_s > 0.0 || tune_tf_delay_total(tf) > 0.0) ? 1 : 0;
	if (!tune_poly_is_zero(&tf->num) && r < need) {
		snprintf(
			err, TUNE_ERR_MAX,
			need ? "with a delay the loop must be strictly proper (numerator degree %d, "
			       "denominator degree %d)"
			     : "the loop must be proper (numerator degree %d above denominator "
			       "degree %d)",
			tf->num.deg, tf->den.deg);
		return -1;
	}
	return 0;
nonfinite:
	snprintf(err, TUNE_ERR_MAX,
		 "a coefficient, hold period or delay is not a finite "
		 "non-negative number");
	return -1;
}

double complex tune_zoh_eval(double t_s, double complex s)
{
	if (t_s <= 0.0)
		return 1.0;
	const double complex z = t_s * s;
	if (cabs(z) < 1e-3)
		return 1.0 - z / 2.0 + z * z / 6.0 - z * z * z / 24.0;
	return (1.0 - cexp(-z)) / z;
}

double complex tune_tf_eval(const struct tune_tf *tf, double complex s)
{
	double complex v = tune_rat_eval(&tf->num, &tf->den, s);
	if (tf->zoh_s > 0.0)
		v *= tune_zoh_eval(tf->zoh_s, s);
	const double tau = tune_tf_delay_total(tf);
	if (tau > 0.0)
		v *= cexp(-tau * s);
	return v;
}

double complex tune_tf_eval_jw(const struct tune_tf *tf, double w_rad_s)
{
	return tune_tf_eval(tf, CMPLX(0.0, w_rad_s));
}

double complex tune_tf_charfn(const struct tune_tf *tf, double k, double complex s)
{
	double complex v = tune_poly_eval(&tf->num, s) * k;
	if (tf->zoh_s > 0.0)
		v *= tune_zoh_eval(tf->zoh_s, s);
	const double tau = tune_tf_delay_total(tf);
	if (tau > 0.0)
		v *= cexp(-tau * s);
	return tune_poly_eval(&tf->den, s) + v;
}

void tune_tf_pade_orders(const struct tune_tf *tf, double w_max_rad_s, double tol_rad, int nmin,
			 struct tune_pade_orders *ord)
{
	/* The hold's approximant is built on e^(-T s): the same error measure. */
	ord->zoh = tf->zoh_s > 0.0 ? tune_pade_order(w_max_rad_s * tf->zoh_s, tol_rad, nmin) : 0;
	for (int i = 0; i < TUNE_TF_NDELAY; i++)
		ord->delay[i] = tf->delay_s[i] > 0.0 ? tune_pade_order(w_max_rad_s * tf->delay_s[i],
								       tol_rad, nmin)
						     : 0;
}

static int mul_frac(struct tune_tf *out, const struct tune_poly *n, const struct tune_poly *d)
{
	if (tune_poly_mul(&out->num, n, &out->num) < 0 ||
	    tune_poly_mul(&out->den, d, &out->den) < 0)
		return -1;
	return 0;
}

int tune_tf_pade(const struct tune_tf *tf, const struct tune_pade_orders *ord, struct tune_tf *out)
{
	struct tune_tf r;
	tune_tf_rational(&r, &tf->num, &tf->den);
	struct tune_poly n, d;
	if (tf->zoh_s > 0.0) {
		if (tune_pade_zoh(tf->zoh_s, ord->zoh, &n, &d) < 0 || mul_frac(&r, &n, &d) < 0)
			return -1;
	}
	for (int i = 0; i < TUNE_TF_NDELAY; i++) {
		if (tf->delay_s[i] <= 0.0)
			continue;
		if (tune_pade_delay(tf->delay_s[i], ord->delay[i], &n, &d) < 0 ||
		    mul_frac(&r, &n, &d) < 0)
			return -1;
	}
	*out = r;
	return 0;
}

int tune_tf_pade2(const struct tune_tf *tf, struct tune_tf *out)
{
	struct tune_pade_orders ord = { .zoh = 2 };
	for (int i = 0; i < TUNE_TF_NDELAY; i++)
		ord.delay[i] = 2;
	return tune_tf_pade(tf, &ord, out);
}

int tune_tf_parse_poly(const char *text, struct tune_poly *p, char err[TUNE_ERR_MAX])
{
	double c[TUNE_POLY_MAXDEG + 1];
	int n = 0;
	const char *q = text;
	for (;;) {
		while (*q == ' ' || *q == ',' || *q == '\t')
			q++;
		if (!*q)
			break;
		if (n > TUNE_POLY_MAXDEG) {
			snprintf(err, TUNE_ERR_MAX, "\"%s\": more than %d coefficients", text,
				 TUNE_POLY_MAXDEG + 1);
			return -1;
		}
		char *end;
		errno = 0;
		const double v = strtod(q, &end);
		if (end == q || (*end && !strchr(" ,\t", *end))) {
			snprintf(err, TUNE_ERR_MAX, "\"%s\": expected numbers separated by spaces",
				 text);
			return -1;
		}
		if (errno == ERANGE || !isfinite(v)) {
			snprintf(err, TUNE_ERR_MAX, "\"%s\": coefficient %d is not a finite number",
				 text, n + 1);
			return -1;
		}
		c[n++] = v;
		q = end;
	}
	if (n == 0) {
		snprintf(err, TUNE_ERR_MAX, "empty coefficient list");
		return -1;
	}
	return tune_poly_set(p, c, n);
}

/* Puts prefix in front of the message in err (truncating its end). */
static void prefix_err(char err[TUNE_ERR_MAX], const char *prefix)
{
	const size_t lp = strlen(prefix);
	size_t le = strnlen(err, TUNE_ERR_MAX - 1);
	if (lp + le > TUNE_ERR_MAX - 1)
		le = TUNE_ERR_MAX - 1 - lp;
	memmove(err + lp, err, le);
	memcpy(err, prefix, lp);
	err[lp + le] = '\0';
}

int tune_tf_from_strings(const char *num, const char *den, double delay_s, struct tune_tf *tf,
			 char err[TUNE_ERR_MAX])
{
	struct tune_poly n, d;
	if (tune_tf_parse_poly(num, &n, err) < 0) {
		prefix_err(err, "--num: ");
		return -1;
	}
	if (tune_tf_parse_poly(den, &d, err) < 0) {
		prefix_err(err, "--den: ");
		return -1;
	}
	if (!(delay_s >= 0.0) || !isfinite(delay_s)) {
		snprintf(err, TUNE_ERR_MAX, "--delay: expected a finite delay >= 0 s");
		return -1;
	}
	tune_tf_rational(tf, &n, &d);
	tf->delay_s[0] = delay_s;
	return tune_tf_check(tf, err);
}
