/*
 * fit_period.h - the period of an oscillation in a uniformly sampled
 * signal (the bit speed of a stick-slip recording), two ways:
 *
 *  zero crossings  the signal minus its centred moving mean (over
 *                  detrend_s, which removes drift and set-point steps but
 *                  not the oscillation) is scanned for upward crossings of
 *                  zero, each counted only after the signal went below -h
 *                  and then above +h, h = 0.25 std (noise cannot make
 *                  extra crossings); the period is the median interval
 *                  between crossings (times interpolated linearly).
 *  autocorrelation the biased autocorrelation of the same detrended signal
 *                  (by FFT, zero-padded against wrap-around); the period is
 *                  the lag of the first local maximum after its first zero
 *                  crossing that reaches half the largest value beyond that
 *                  zero (so a small ripple is not taken for the period),
 *                  refined by a parabola through the three samples.
 *
 * Either may find nothing (a steady signal): its period is then NaN.
 * Invariants: the input is not modified; allocations are freed on return.
 */
#ifndef RTRIG_RIGFIT_FIT_PERIOD_H
#define RTRIG_RIGFIT_FIT_PERIOD_H

#include <stddef.h>

#include "tools/rigfit/fit_csv.h"

struct fit_period {
	double zc_period_s;      /* median crossing interval, NaN if < 2 crossings */
	double zc_mean_s, zc_std_s;
	size_t zc_cycles;        /* intervals between crossings */
	double acf_period_s;     /* NaN when no peak */
	double acf_peak;         /* normalised autocorrelation there (<= 1) */
	double detrended_std;    /* of the detrended signal (same unit as x) */
};

/* x sampled every dt_s (n samples). 0, or -1 with err (out of memory). */
int fit_period(const double *x, size_t n, double dt_s, double detrend_s, struct fit_period *p,
	       char err[FIT_ERR_MAX]);

#endif
