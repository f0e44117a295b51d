/*
 * fit_law.h - the rock-bit law fit: tau = mu F^a RPM^b s(RPM), where
 * s(RPM) = 1 - exp(-RPM / RPM0) is the law's smoothing near zero speed
 * (PHYSICS.md "Rock-bit law"; RPM0 known, or fitted as a fourth parameter),
 * or s = 1 when RPM0 is 0.
 *
 * Method: an ordinary least-squares fit of log(tau / s) = log mu + a log F
 * + b log RPM gives the start; a weighted nonlinear least-squares fit of
 * tau itself (GSL multifit_nlinear, Levenberg-Marquardt trust region,
 * analytic Jacobian) refines it, minimising sum w_i (tau_i - model_i)^2
 * with w_i = 1 / sigma_i^2 (or 1). Standard errors are the square roots of
 * the diagonal of s^2 (J^T W J)^-1 at the solution, s^2 = chi^2 / (n - p)
 * (the residual variance, so only relative weights matter); 95% intervals
 * are estimate +- t(0.975, n - p) se. A fitted RPM0 is solved for as
 * log RPM0 (it must stay positive) and its interval is exp(log RPM0 +- t se).
 *
 * Units at this boundary are the law's own: F in N, speed in RPM, torque in
 * N·m (PHYSICS.md). Invariants: nothing is allocated that outlives a call;
 * a failed fit returns -1 with a sentence, never a partial result.
 */
#ifndef RTRIG_RIGFIT_FIT_LAW_H
#define RTRIG_RIGFIT_FIT_LAW_H

#include <stdbool.h>
#include <stddef.h>

#include "tools/rigfit/fit_csv.h"

enum { FIT_MU, FIT_A, FIT_B, FIT_RPM0, FIT_NP };

struct fit_law_point {
	double wob_n;
	double rpm;      /* > 0 (the caller folds the sign: the law is odd) */
	double tob_nm;   /* > 0 */
	double sigma_nm; /* uncertainty of tob_nm; used when weighted */
};

struct fit_law_opts {
	double rpm0_rpm; /* smoothing speed (start value when fitted); 0: s = 1 */
	bool fit_rpm0;   /* fit RPM0 too (needs plateaus near RPM0) */
	bool weighted;   /* w_i = 1 / sigma_i^2, else 1 */
};

struct fit_law_result {
	size_t n, np, dof;
	double start[FIT_NP];          /* log-linear start (mu, a, b, rpm0) */
	double p[FIT_NP], se[FIT_NP];  /* estimates and standard errors */
	double lo[FIT_NP], hi[FIT_NP]; /* 95% confidence intervals */
	double t975;                   /* Student t quantile used */
	double r2;                     /* 1 - SS_res / SS_tot, unweighted, on tau */
	double rms_nm;                 /* sqrt(SS_res / n) */
	double chi2_dof;               /* weighted chi^2 / (n - p) */
	double smooth_min;             /* smallest s(RPM) over the points */
	size_t iterations;
	const char *stop;              /* why the solver stopped */
};

/* Fits n points. fitted_nm (NULL or [n]) receives the model at each point.
 * 0, or -1 with err (too few points, no spread in F or RPM, no
 * convergence). */
int fit_law(const struct fit_law_point *pt, size_t n, const struct fit_law_opts *o,
	    struct fit_law_result *r, double *fitted_nm, char err[FIT_ERR_MAX]);

/* The law at F (N) and speed (RPM > 0) with parameters p (p[FIT_RPM0] is
 * RPM0 in RPM; 0 for no smoothing). */
double fit_law_eval(const double p[FIT_NP], double wob_n, double rpm);

#endif
