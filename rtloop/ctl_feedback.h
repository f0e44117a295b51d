/*
 * ctl_feedback.h - the paper's down-hole feedback correction and the WOB
 * reference it feeds.
 *
 *   dF1 = K (s + zc)(omega1 - omega2,meas)
 * with omega1 constant and the sensor sending domega2, evaluated as
 *   dF1 = K (-domega2,meas) + K zc (omega1 - omega2,meas)
 * so a held telemetry signal is never differentiated. K in N s^2/rad, zc in
 * 1/s, speeds in rad/s, domega2 in rad/s^2, dF1 in N. omega1 is taken as
 * constant, as in the paper's design: while the top speed ramps to a new
 * set point (at most control.omega_ramp_rad_s2) the K domega1 term is
 * left out, and a live change of K or zc at full fade steps the reference
 * by the change of dF1 (the WOB PI and its rate limits smooth the feed).
 *
 * Invariants
 *  - The correction applied is alpha dF1, alpha in [0, 1] ramped at
 *    1/fade_s toward 1 in feedback mode and toward 0 otherwise (and while
 *    the delayed down-hole values are not all from a fresh sensor, see
 *    ctl_downhole_settled()): entering or leaving feedback never steps the
 *    WOB reference.
 *  - The WOB reference (set point + correction) is clamped to
 *    [wob_min, wob_max]; the clamp is reported.
 *  - No sign is assumed: K may be negative (with delays the useful sign can
 *    reverse, PHYSICS.md [5]).
 */
#ifndef RTRIG_RTLOOP_CTL_FEEDBACK_H
#define RTRIG_RTLOOP_CTL_FEEDBACK_H

#include <stdbool.h>

/* The law, N. */
double ctl_feedback_law(double k_n_s2_per_rad, double zc_per_s, double omega1_rad_s,
			double omega2_meas_rad_s, double domega2_meas_rad_s2);

struct ctl_feedback {
	double alpha;  /* fade factor, 0..1 */
	double raw_n;  /* last dF1 before the fade */
	double corr_n; /* last alpha dF1 */
};

void ctl_feedback_init(struct ctl_feedback *fb);

/* Moves alpha one step toward 1 (on) or 0 (off); fade_s = 0 switches at once. */
void ctl_feedback_fade(struct ctl_feedback *fb, bool on, double fade_s, double dt_s);

/* Evaluates the law (settled: the down-hole values are real; otherwise the
 * last law value is kept, never one of frozen values) and returns the
 * faded correction alpha dF1 (N). */
double ctl_feedback_step(struct ctl_feedback *fb, bool settled, double k_n_s2_per_rad,
			 double zc_per_s, double omega1_rad_s, double omega2_meas_rad_s,
			 double domega2_meas_rad_s2);

/* Set point plus correction, clamped to [wob_min_n, wob_max_n]. *clamped
 * tells whether the clamp acted. */
double ctl_wob_reference(double setpoint_n, double corr_n, double wob_min_n, double wob_max_n,
			 bool *clamped);

#endif
