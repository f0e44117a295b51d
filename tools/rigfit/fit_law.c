/*
 * fit_law.c - see fit_law.h. Invariants kept here: every GSL object made
 * in a call is freed on every path; GSL's abort-on-error handler is not
 * relied on (the caller turns it off); the solver's vector holds
 * (mu, a, b[, log RPM0]).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "tools/rigfit/fit_law.h"

struct data {
	const struct fit_law_point *pt;
	size_t n;
	bool fit_rpm0;
	double rpm0; /* fixed RPM0 when not fitted (0: no smoothing) */
};

static double smooth(double rpm, double rpm0)
{
	return rpm0 > 0 ? -expm1(-rpm / rpm0) : 1.0;
}

double fit_law_eval(const double p[FIT_NP], double wob_n, double rpm)
{
	return p[FIT_MU] * pow(wob_n, p[FIT_A]) * pow(rpm, p[FIT_B]) * smooth(rpm, p[FIT_RPM0]);
}

static double rpm0_of(const gsl_vector *x, const struct data *d)
{
	return d->fit_rpm0 ? exp(gsl_vector_get(x, 3)) : d->rpm0;
}

static int model_f(const gsl_vector *x, void *params, gsl_vector *f)
{
	const struct data *d = params;
	double p[FIT_NP] = { gsl_vector_get(x, 0), gsl_vector_get(x, 1), gsl_vector_get(x, 2),
			     rpm0_of(x, d) };
	for (size_t i = 0; i < d->n; i++)
		gsl_vector_set(f, i, fit_law_eval(p, d->pt[i].wob_n, d->pt[i].rpm) - d->pt[i].tob_nm);
	return GSL_SUCCESS;
}

static int model_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
	const struct data *d = params;
	double mu = gsl_vector_get(x, 0), a = gsl_vector_get(x, 1), b = gsl_vector_get(x, 2);
	double r0 = rpm0_of(x, d);
	for (size_t i = 0; i < d->n; i++) {
		double F = d->pt[i].wob_n, R = d->pt[i].rpm;
		double base = pow(F, a) * pow(R, b); /* F^a R^b */
		double s = smooth(R, r0);
		double m = mu * base * s;
		gsl_matrix_set(J, i, 0, base * s);
		gsl_matrix_set(J, i, 1, m * log(F));
		gsl_matrix_set(J, i, 2, m * log(R));
		if (d->fit_rpm0) /* d s / d log R0 = -exp(-R/R0) R/R0 */
			gsl_matrix_set(J, i, 3, -mu * base * exp(-R / r0) * R / r0);
	}
	return GSL_SUCCESS;
}

static double spread(const struct fit_law_point *pt, size_t n, int which, double *mean)
{
	double s = 0, s2 = 0;
	for (size_t i = 0; i < n; i++) {
		double v = log(which ? pt[i].rpm : pt[i].wob_n);
		s += v;
		s2 += v * v;
	}
	*mean = s / (double)n;
	double var = s2 / (double)n - *mean * *mean;
	return var > 0 ? sqrt(var) : 0;
}

/* Refuses designs that cannot identify a and b. */
static int check_design(const struct fit_law_point *pt, size_t n, const struct fit_law_opts *o,
			char err[FIT_ERR_MAX])
{
	size_t np = o->fit_rpm0 ? 4 : 3;
	if (n < np + 1) {
		snprintf(err, FIT_ERR_MAX, "%zu usable plateaus: at least %zu are needed for %zu "
			 "parameters and a residual variance", n, np + 1, np);
		return -1;
	}
	for (size_t i = 0; i < n; i++)
		if (!(pt[i].wob_n > 0 && pt[i].rpm > 0 && pt[i].tob_nm > 0)) {
			snprintf(err, FIT_ERR_MAX, "point %zu: WOB, speed and TOB must be positive", i);
			return -1;
		}
	double mf, mr;
	double sf = spread(pt, n, 0, &mf), sr = spread(pt, n, 1, &mr);
	if (sf < 1e-3 || sr < 1e-3) {
		snprintf(err, FIT_ERR_MAX, "%s does not vary across the plateaus (log spread %.2g): "
			 "%s cannot be identified", sf < 1e-3 ? "WOB" : "bit speed",
			 sf < 1e-3 ? sf : sr, sf < 1e-3 ? "a" : "b");
		return -1;
	}
	double c = 0;
	for (size_t i = 0; i < n; i++)
		c += (log(pt[i].wob_n) - mf) * (log(pt[i].rpm) - mr);
	c /= (double)n * sf * sr;
	if (fabs(c) > 0.9999) {
		snprintf(err, FIT_ERR_MAX, "WOB and bit speed vary together across the plateaus "
			 "(correlation of their logs %.5f): a and b cannot be told apart", c);
		return -1;
	}
	if (o->fit_rpm0) {
		size_t low = 0;
		for (size_t i = 0; i < n; i++)
			low += pt[i].rpm < 3 * o->rpm0_rpm;
		if (low < 2) {
			snprintf(err, FIT_ERR_MAX, "fitting RPM0 needs plateaus near it: %zu below "
				 "3 RPM0 = %g RPM (at least 2)", low, 3 * o->rpm0_rpm);
			return -1;
		}
	}
	return 0;
}

/* Ordinary least squares on log(tau / s) = log mu + a log F + b log RPM. */
static int loglinear(const struct fit_law_point *pt, size_t n, double rpm0, double start[3],
		     char err[FIT_ERR_MAX])
{
	gsl_matrix *X = gsl_matrix_alloc(n, 3), *cov = gsl_matrix_alloc(3, 3);
	gsl_vector *y = gsl_vector_alloc(n), *c = gsl_vector_alloc(3);
	gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc(n, 3);
	int rc = -1;
	if (!X || !cov || !y || !c || !w) {
		snprintf(err, FIT_ERR_MAX, "out of memory");
		goto out;
	}
	for (size_t i = 0; i < n; i++) {
		gsl_matrix_set(X, i, 0, 1);
		gsl_matrix_set(X, i, 1, log(pt[i].wob_n));
		gsl_matrix_set(X, i, 2, log(pt[i].rpm));
		gsl_vector_set(y, i, log(pt[i].tob_nm / smooth(pt[i].rpm, rpm0)));
	}
	double chisq;
	int st = gsl_multifit_linear(X, y, c, cov, &chisq, w);
	if (st) {
		snprintf(err, FIT_ERR_MAX, "log-linear start: %s", gsl_strerror(st));
		goto out;
	}
	start[0] = exp(gsl_vector_get(c, 0));
	start[1] = gsl_vector_get(c, 1);
	start[2] = gsl_vector_get(c, 2);
	rc = 0;
out:
	gsl_matrix_free(X);
	gsl_matrix_free(cov);
	gsl_vector_free(y);
	gsl_vector_free(c);
	gsl_multifit_linear_free(w);
	return rc;
}

static void summarise(const struct fit_law_point *pt, size_t n, struct fit_law_result *r,
		      double *fitted)
{
	double mean = 0, ss_tot = 0, ss_res = 0;
	for (size_t i = 0; i < n; i++)
		mean += pt[i].tob_nm / (double)n;
	r->smooth_min = 1;
	for (size_t i = 0; i < n; i++) {
		double m = fit_law_eval(r->p, pt[i].wob_n, pt[i].rpm);
		if (fitted)
			fitted[i] = m;
		ss_res += (pt[i].tob_nm - m) * (pt[i].tob_nm - m);
		ss_tot += (pt[i].tob_nm - mean) * (pt[i].tob_nm - mean);
		double s = smooth(pt[i].rpm, r->p[FIT_RPM0]);
		if (s < r->smooth_min)
			r->smooth_min = s;
	}
	r->r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : NAN;
	r->rms_nm = sqrt(ss_res / (double)n);
}

int fit_law(const struct fit_law_point *pt, size_t n, const struct fit_law_opts *o,
	    struct fit_law_result *r, double *fitted_nm, char err[FIT_ERR_MAX])
{
	memset(r, 0, sizeof *r);
	err[0] = '\0';
	if (o->fit_rpm0 && !(o->rpm0_rpm > 0)) {
		snprintf(err, FIT_ERR_MAX, "fitting RPM0 needs a positive start value");
		return -1;
	}
	if (check_design(pt, n, o, err) < 0)
		return -1;
	const size_t np = o->fit_rpm0 ? 4 : 3;
	if (loglinear(pt, n, o->rpm0_rpm, r->start, err) < 0)
		return -1;
	r->start[FIT_RPM0] = o->rpm0_rpm;

	struct data d = { .pt = pt, .n = n, .fit_rpm0 = o->fit_rpm0, .rpm0 = o->rpm0_rpm };
	gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
	par.trs = gsl_multifit_nlinear_trs_lm;
	gsl_multifit_nlinear_workspace *w =
		gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, n, np);
	gsl_vector *x = gsl_vector_alloc(np), *wts = gsl_vector_alloc(n);
	gsl_matrix *cov = gsl_matrix_alloc(np, np);
	int rc = -1;
	if (!w || !x || !wts || !cov) {
		snprintf(err, FIT_ERR_MAX, "out of memory");
		goto out;
	}
	for (size_t k = 0; k < 3; k++)
		gsl_vector_set(x, k, r->start[k]);
	if (o->fit_rpm0)
		gsl_vector_set(x, 3, log(o->rpm0_rpm));
	for (size_t i = 0; i < n; i++) {
		double s = pt[i].sigma_nm;
		if (o->weighted && !(s > 0 && isfinite(s))) {
			snprintf(err, FIT_ERR_MAX, "point %zu: weighted fit needs a positive sigma", i);
			goto out;
		}
		gsl_vector_set(wts, i, o->weighted ? 1 / (s * s) : 1.0);
	}
	gsl_multifit_nlinear_fdf fdf = { .f = model_f, .df = model_df, .fvv = NULL, .n = n,
					 .p = np, .params = &d };
	int st = gsl_multifit_nlinear_winit(x, wts, &fdf, w);
	int info = 0;
	if (!st)
		st = gsl_multifit_nlinear_driver(200, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
	if (st) {
		snprintf(err, FIT_ERR_MAX, "nonlinear fit did not converge: %s (after %zu iterations)",
			 gsl_strerror(st), gsl_multifit_nlinear_niter(w));
		goto out;
	}
	const gsl_vector *xs = gsl_multifit_nlinear_position(w);
	const gsl_vector *f = gsl_multifit_nlinear_residual(w); /* weighted */
	double chi2;
	gsl_blas_ddot(f, f, &chi2);
	st = gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, cov);
	if (st) {
		snprintf(err, FIT_ERR_MAX, "covariance: %s", gsl_strerror(st));
		goto out;
	}
	r->n = n;
	r->np = np;
	r->dof = n - np;
	r->chi2_dof = chi2 / (double)r->dof;
	r->t975 = gsl_cdf_tdist_Pinv(0.975, (double)r->dof);
	r->iterations = gsl_multifit_nlinear_niter(w);
	r->stop = info == 1 ? "small step" : info == 2 ? "small gradient" : "converged";
	for (size_t k = 0; k < np; k++) {
		double v = gsl_vector_get(xs, k);
		double se = sqrt(gsl_matrix_get(cov, k, k) * r->chi2_dof);
		if (!isfinite(v) || !isfinite(se)) {
			snprintf(err, FIT_ERR_MAX, "the fit ended on a non-finite parameter or error");
			goto out;
		}
		if (k == 3) { /* solved as log RPM0 */
			r->p[k] = exp(v);
			r->se[k] = r->p[k] * se; /* delta method */
			r->lo[k] = exp(v - r->t975 * se);
			r->hi[k] = exp(v + r->t975 * se);
		} else {
			r->p[k] = v;
			r->se[k] = se;
			r->lo[k] = v - r->t975 * se;
			r->hi[k] = v + r->t975 * se;
		}
	}
	if (!o->fit_rpm0)
		r->p[FIT_RPM0] = r->lo[FIT_RPM0] = r->hi[FIT_RPM0] = o->rpm0_rpm;
	summarise(pt, n, r, fitted_nm);
	rc = 0;
out:
	gsl_multifit_nlinear_free(w);
	gsl_vector_free(x);
	gsl_vector_free(wts);
	gsl_matrix_free(cov);
	return rc;
}
