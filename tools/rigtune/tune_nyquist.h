/*
 * tune_nyquist.h - the Nyquist criterion with exact delays: encirclements
 * of the critical point and the closed-loop right-half-plane pole count.
 *
 * Sign convention (rigtune's, everywhere): negative feedback, the loop
 * closed with gain k has the characteristic equation
 *     1 + k L(s) = 0,
 * which for the rig's L = K_c G_p G_s G_a is PHYSICS.md's
 *     J2 s^2 + (a2_SI + c2) s + k_t - a1 s K (s + zc) G_s G_a = 0
 * (G_p carries the minus sign of -a1 s). The contour encloses the right
 * half plane clockwise, so with N the clockwise encirclements of -1/k by L
 * and P the open-loop poles in the open right half plane,
 *     Z = N + P   closed-loop poles in the open right half plane
 * (a closed-loop pole on the axis puts the curve through -1/k: marginal).
 * Poles of L on the axis are excluded by right indentations (not in P).
 *
 * Invariants
 *  - N comes from the continuous change of arg(L - q) along the sampled
 *    contour, doubled by symmetry; the count is trusted only when every
 *    step is below 2 rad, the curve stays clear of q and N is within 0.05
 *    of an integer; otherwise `marginal` is set (a closed-loop pole on or
 *    within numerical reach of the axis) and Z is not a verdict.
 *  - k = 0 is the open loop: N = 0, Z = P.
 */
#ifndef RTRIG_RIGTUNE_TUNE_NYQUIST_H
#define RTRIG_RIGTUNE_TUNE_NYQUIST_H

#include <stdbool.h>

#include "tools/rigtune/tune_path.h"

struct tune_nyquist {
	int p_rhp;      /* open-loop poles, open right half plane */
	int p_axis;     /* open-loop poles on the axis (Im >= 0) */
	double winding; /* N before rounding */
	int n_cw;       /* clockwise encirclements of -1/k */
	int z_rhp;      /* closed-loop poles in the right half plane */
	bool marginal;
};

/* Clockwise encirclements of q by the whole contour's image, from the
 * upper-half samples (doubled). *ok is false when the samples do not
 * resolve the curve around q. */
double tune_nyquist_winding(const struct tune_path *path, double complex q, bool *ok);

/* The count for the loop closed with gain k, from a path built for it (or
 * for any target, with gain_max >= |k|). */
void tune_nyquist_from_path(const struct tune_path *path, double k, struct tune_nyquist *out);

/* Builds the path resolved around -1/k and counts. 0, or -1 with err. */
int tune_nyquist_count(const struct tune_tf *tf, double k, struct tune_nyquist *out,
		       char err[TUNE_ERR_MAX]);

/* True when the count says the closed loop is stable (Z = 0, not marginal). */
bool tune_nyquist_stable(const struct tune_nyquist *ny);

#endif
