/*
 * fit_dsine.c - the damped-sine fit of fit_decay.h:
 *   x(t) = e^(-sigma tau) (A cos wd tau + B sin wd tau) + C,  tau = t - t0,
 * over the decay's rows. A, B and C start from linear least squares with
 * the decrement's sigma and wd held; then all five by GSL multifit_nlinear
 * (Levenberg-Marquardt trust region, analytic Jacobian). Invariants kept
 * here: every GSL object is freed on every path; the covariance is scaled
 * by chi^2 / (n - 5).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "tools/rigfit/fit_decay.h"

enum { P_A, P_B, P_SIGMA, P_WD, P_C, NP };

struct data {
	const double *t, *x;
	size_t n;
	double t0;
};

static int model_f(const gsl_vector *p, void *params, gsl_vector *f)
{
	const struct data *d = params;
	double A = gsl_vector_get(p, P_A), B = gsl_vector_get(p, P_B);
	double s = gsl_vector_get(p, P_SIGMA), w = gsl_vector_get(p, P_WD), C = gsl_vector_get(p, P_C);
	for (size_t i = 0; i < d->n; i++) {
		double tau = d->t[i] - d->t0, e = exp(-s * tau);
		gsl_vector_set(f, i, e * (A * cos(w * tau) + B * sin(w * tau)) + C - d->x[i]);
	}
	return GSL_SUCCESS;
}

static int model_df(const gsl_vector *p, void *params, gsl_matrix *J)
{
	const struct data *d = params;
	double A = gsl_vector_get(p, P_A), B = gsl_vector_get(p, P_B);
	double s = gsl_vector_get(p, P_SIGMA), w = gsl_vector_get(p, P_WD);
	for (size_t i = 0; i < d->n; i++) {
		double tau = d->t[i] - d->t0, e = exp(-s * tau);
		double c = cos(w * tau), sn = sin(w * tau);
		gsl_matrix_set(J, i, P_A, e * c);
		gsl_matrix_set(J, i, P_B, e * sn);
		gsl_matrix_set(J, i, P_SIGMA, -tau * e * (A * c + B * sn));
		gsl_matrix_set(J, i, P_WD, tau * e * (-A * sn + B * c));
		gsl_matrix_set(J, i, P_C, 1.0);
	}
	return GSL_SUCCESS;
}

/* A, B, C by linear least squares at fixed sigma, wd. */
static int linear_start(const struct data *d, double s, double w, double abc[3],
			char err[FIT_ERR_MAX])
{
	gsl_matrix *X = gsl_matrix_alloc(d->n, 3), *cov = gsl_matrix_alloc(3, 3);
	gsl_vector *y = gsl_vector_alloc(d->n), *c = gsl_vector_alloc(3);
	gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc(d->n, 3);
	int rc = -1;
	if (!X || !cov || !y || !c || !ws) {
		snprintf(err, FIT_ERR_MAX, "out of memory");
		goto out;
	}
	for (size_t i = 0; i < d->n; i++) {
		double tau = d->t[i] - d->t0, e = exp(-s * tau);
		gsl_matrix_set(X, i, 0, e * cos(w * tau));
		gsl_matrix_set(X, i, 1, e * sin(w * tau));
		gsl_matrix_set(X, i, 2, 1.0);
		gsl_vector_set(y, i, d->x[i]);
	}
	double chisq;
	int st = gsl_multifit_linear(X, y, c, cov, &chisq, ws);
	if (st) {
		snprintf(err, FIT_ERR_MAX, "damped-sine start: %s", gsl_strerror(st));
		goto out;
	}
	for (int k = 0; k < 3; k++)
		abc[k] = gsl_vector_get(c, (size_t)k);
	rc = 0;
out:
	gsl_matrix_free(X);
	gsl_matrix_free(cov);
	gsl_vector_free(y);
	gsl_vector_free(c);
	gsl_multifit_linear_free(ws);
	return rc;
}

int fit_decay_dsine(const struct fit_decay_in *in, struct fit_decay *d, char err[FIT_ERR_MAX])
{
	struct data D = { .t = in->t_s + d->i0, .x = in->x + d->i0, .n = d->i1 - d->i0,
			  .t0 = in->t_s[d->i0] };
	double abc[3];
	if (linear_start(&D, d->ld_sigma_per_s, d->ld_wd_rad_s, abc, err) < 0)
		return -1;
	gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
	par.trs = gsl_multifit_nlinear_trs_lm;
	gsl_multifit_nlinear_workspace *w =
		gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, D.n, NP);
	gsl_vector *p = gsl_vector_alloc(NP);
	gsl_matrix *cov = gsl_matrix_alloc(NP, NP);
	int rc = -1;
	if (!w || !p || !cov) {
		snprintf(err, FIT_ERR_MAX, "out of memory");
		goto out;
	}
	gsl_vector_set(p, P_A, abc[0]);
	gsl_vector_set(p, P_B, abc[1]);
	gsl_vector_set(p, P_SIGMA, d->ld_sigma_per_s);
	gsl_vector_set(p, P_WD, d->ld_wd_rad_s);
	gsl_vector_set(p, P_C, abc[2]);
	gsl_multifit_nlinear_fdf fdf = { .f = model_f, .df = model_df, .fvv = NULL, .n = D.n,
					 .p = NP, .params = &D };
	int info = 0;
	int st = gsl_multifit_nlinear_init(p, &fdf, w);
	if (!st)
		st = gsl_multifit_nlinear_driver(200, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
	if (st) {
		snprintf(err, FIT_ERR_MAX, "damped-sine fit did not converge: %s", gsl_strerror(st));
		goto out;
	}
	const gsl_vector *x = gsl_multifit_nlinear_position(w);
	const gsl_vector *f = gsl_multifit_nlinear_residual(w);
	double chi2;
	gsl_blas_ddot(f, f, &chi2);
	st = gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, cov);
	if (st) {
		snprintf(err, FIT_ERR_MAX, "damped-sine covariance: %s", gsl_strerror(st));
		goto out;
	}
	double s2 = chi2 / (double)(D.n - NP);
	double s = gsl_vector_get(x, P_SIGMA), wd = fabs(gsl_vector_get(x, P_WD));
	d->sigma_per_s = s;
	d->wd_rad_s = wd;
	d->cov_sw[0][0] = s2 * gsl_matrix_get(cov, P_SIGMA, P_SIGMA);
	d->cov_sw[0][1] = d->cov_sw[1][0] = s2 * gsl_matrix_get(cov, P_SIGMA, P_WD);
	d->cov_sw[1][1] = s2 * gsl_matrix_get(cov, P_WD, P_WD);
	d->se_sigma = sqrt(d->cov_sw[0][0]);
	d->se_wd = sqrt(d->cov_sw[1][1]);
	double wn = hypot(s, wd);
	d->wn_rad_s = wn;
	d->zeta = s / wn;
	/* gradients of wn and zeta with respect to (sigma, wd) */
	double gw[2] = { s / wn, wd / wn }, gz[2] = { wd * wd / (wn * wn * wn), -s * wd / (wn * wn * wn) };
	double vw = 0, vz = 0;
	for (int i = 0; i < 2; i++)
		for (int j = 0; j < 2; j++) {
			vw += gw[i] * d->cov_sw[i][j] * gw[j];
			vz += gz[i] * d->cov_sw[i][j] * gz[j];
		}
	d->se_wn = sqrt(fmax(0, vw));
	d->se_zeta = sqrt(fmax(0, vz));
	d->amp0 = hypot(gsl_vector_get(x, P_A), gsl_vector_get(x, P_B));
	d->offset = gsl_vector_get(x, P_C);
	double mean = 0, ss_tot = 0;
	for (size_t i = 0; i < D.n; i++)
		mean += D.x[i] / (double)D.n;
	for (size_t i = 0; i < D.n; i++)
		ss_tot += (D.x[i] - mean) * (D.x[i] - mean);
	d->rms = sqrt(chi2 / (double)D.n);
	d->r2 = ss_tot > 0 ? 1 - chi2 / ss_tot : NAN;
	d->iterations = gsl_multifit_nlinear_niter(w);
	if (!(s > 0) || !isfinite(d->se_sigma) || !isfinite(d->se_wd)) {
		snprintf(err, FIT_ERR_MAX, "damped-sine fit: no decay found (sigma %.3g 1/s)", s);
		goto out;
	}
	rc = 0;
out:
	gsl_multifit_nlinear_free(w);
	gsl_vector_free(p);
	gsl_matrix_free(cov);
	return rc;
}
