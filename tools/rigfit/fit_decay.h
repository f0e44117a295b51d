/*
 * fit_decay.h - natural frequency and damping of the torsional mode from a
 * free-decay recording: the bit off bottom, the top drive stopped (theta1
 * fixed), so that J2 theta2'' = -k_t (theta2 - theta1) - c2 omega2 and the
 * windup and the bit speed both ring down as
 *
 *   x(t) = e^(-sigma t) (A cos wd t + B sin wd t) + C,
 *   sigma = zeta wn,  wd = wn sqrt(1 - zeta^2),  wn = sqrt(k_t / J2),
 *   c2 = 2 zeta sqrt(k_t J2) = 2 J2 sigma = 2 k_t sigma / wn^2.
 *
 * The decay starts where the top drive has stopped for good (|omega1| at
 * or below stopped_rad_s from there to the end, plus settle_s), or at
 * from_s; it must stay off bottom (WOB at or below wob_off_n) throughout.
 *
 * Two estimates:
 *  logarithmic decrement  half-cycle extremes of x - mean (between
 *                         crossings with a hysteresis of 5% of the largest
 *                         excursion): sigma from a straight-line fit of
 *                         log|extreme| against time, wd from a straight
 *                         line through the crossing times (half periods);
 *                         delta = sigma Td, zeta = delta / sqrt(4 pi^2 + delta^2)
 *  damped-sine fit        the model above by nonlinear least squares (GSL
 *                         multifit_nlinear), started from the decrement,
 *                         standard errors scaled by the residual variance
 *                         (they assume independent residuals: a signal held
 *                         between sensor samples makes them optimistic).
 *
 * Invariants: SI throughout; nothing allocated outlives a call.
 */
#ifndef RTRIG_RIGFIT_FIT_DECAY_H
#define RTRIG_RIGFIT_FIT_DECAY_H

#include <stddef.h>

#include "tools/rigfit/fit_csv.h"

struct fit_decay_in {
	const double *t_s, *x;        /* the ringing signal (windup or bit speed) */
	const double *omega1_rad_s;   /* NULL: the top drive is taken as stopped */
	const double *wob_n;          /* NULL: the bit is taken as off bottom */
	const int *line;
	size_t n;
	const char *path;
};

struct fit_decay_opts {
	double stopped_rad_s; /* default 0.05 rad/s */
	double wob_off_n;     /* default 1 N */
	double settle_s;      /* default 0.2 s after the top drive stopped */
	double from_s, to_s;  /* NaN: automatic / the end */
};

#define FIT_DECAY_DEFAULTS                                                                   \
	{ .stopped_rad_s = 0.05, .wob_off_n = 1.0, .settle_s = 0.2, .from_s = NAN, .to_s = NAN }

struct fit_decay {
	double t0_s, t1_s;
	size_t i0, i1;         /* rows [i0, i1) analysed */
	/* logarithmic decrement */
	size_t half_cycles;
	double ld_sigma_per_s, ld_wd_rad_s, ld_delta, ld_zeta, ld_wn_rad_s;
	/* damped-sine fit */
	double sigma_per_s, wd_rad_s, wn_rad_s, zeta;
	double se_sigma, se_wd, se_wn, se_zeta;
	double cov_sw[2][2];   /* covariance of (sigma, wd), scaled */
	double amp0, offset, rms, r2;
	size_t iterations;
};

/* 0; -1 with err for an input problem (times not increasing); -2 with err
 * when the data hold no usable decay (top drive still turning, bit on
 * bottom, too few cycles, no convergence). */
int fit_decay(const struct fit_decay_in *in, const struct fit_decay_opts *o, struct fit_decay *d,
	      char err[FIT_ERR_MAX]);

/* c2 and its standard error from the fit, given k_t (N·m/rad) or J2
 * (kg·m²). */
void fit_decay_c2_from_kt(const struct fit_decay *d, double k_t, double *c2, double *se);
void fit_decay_c2_from_j2(const struct fit_decay *d, double j2, double *c2, double *se);

/* The damped-sine fit over rows [i0, i1), from the decrement's sigma, wd
 * (fills the fit's fields of d). 0, or -1 with err. */
int fit_decay_dsine(const struct fit_decay_in *in, struct fit_decay *d, char err[FIT_ERR_MAX]);

#endif
