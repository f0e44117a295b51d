/*
 * tune_path.h - the upper half of the Nyquist contour, sampled adaptively:
 * the exact-delay frequency response that margins, Nyquist counts, Bode and
 * Nyquist plots and the D-decomposition all read.
 *
 * The contour runs up the imaginary axis from the real axis (s = 0, or
 * s = eps on a quarter circle around a pole at 0) to s = j w_hi, with a
 * small right half circle around every pole on the axis. The lower half
 * is its mirror image (L(conj s) = conj L(s)) and the large arc adds
 * nothing once L has fallen below the significance level (checked).
 *
 * Invariants
 *  - Resolution: between consecutive points, wherever gain_max |L| > 1e-3,
 *    arg L changes by at most TUNE_PATH_DPHASE rad and ln|L| by at most
 *    TUNE_PATH_DLOG; with a target point q, the chord is also at most 0.3
 *    times the distance to q. A segment that cannot meet this within the
 *    bisection depth clears `resolved` (the curve passes through q, or L
 *    has a pole the indentation missed).
 *  - Range: below w_lo the response follows its asymptote c (j w)^m
 *    (|L| > 1e3 with integrators, gain_max |L| < 1e-3 with zeros at 0, or
 *    constant); beyond w_hi a bound on |L| (rational part times the hold's
 *    2/(T w)) stays under the significance level.
 *  - Points are in contour order; on-axis points have strictly increasing w.
 */
#ifndef RTRIG_RIGTUNE_TUNE_PATH_H
#define RTRIG_RIGTUNE_TUNE_PATH_H

#include <complex.h>
#include <stdbool.h>
#include <stddef.h>

#include "tools/rigtune/tune_tf.h"

#define TUNE_PATH_DPHASE 0.1
#define TUNE_PATH_DLOG 0.1
#define TUNE_PATH_SIGNIF 1e-3

struct tune_path_pt {
	double complex s; /* the contour point */
	double complex L; /* L(s), exact */
	double w_rad_s;   /* Im s */
	bool on_axis;     /* s = j w (false on an indentation) */
};

struct tune_path_opts {
	double gain_max; /* largest |k| the loop will be scaled by (>= 1 used) */
	int per_decade;  /* base logarithmic grid (>= 10 used) */
	bool has_target;
	double complex target; /* resolve the curve relative to this point */
};

struct tune_path {
	struct tune_path_pt *pt;
	size_t n, cap;
	double w_lo_rad_s, w_hi_rad_s;
	int p_rhp;            /* poles of den with Re s > 0 */
	int p_axis;           /* poles on the axis (Im >= 0), indented around */
	double complex l_inf; /* lim L(j w), w -> inf: 0 unless biproper */
	bool resolved;
};

/* Samples the contour for tf. 0, or -1 with err (tf fails tune_tf_check,
 * allocation, root finding). */
int tune_path_build(const struct tune_tf *tf, const struct tune_path_opts *o,
		    struct tune_path *path, char err[TUNE_ERR_MAX]);

void tune_path_free(struct tune_path *path);

/* The default options: gain_max 1, 40 points a decade, no target. */
struct tune_path_opts tune_path_defaults(void);

/* Open-loop poles of tf in the open right half plane and on the axis, as
 * tune_path_build counts them. -1 when the roots cannot be found. */
int tune_path_count_poles(const struct tune_tf *tf, int *p_rhp, int *p_axis);

#endif
