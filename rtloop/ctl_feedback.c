/*
 * ctl_feedback.c - down-hole feedback law, its fade and the WOB reference
 * clamp (see ctl_feedback.h).
 */
#include "rtloop/ctl_feedback.h"
#include "rtloop/ctl_ramp.h"

double ctl_feedback_law(double k_n_s2_per_rad, double zc_per_s, double omega1_rad_s,
			double omega2_meas_rad_s, double domega2_meas_rad_s2)
{
	/* K (s + zc) applied to (omega1 - omega2) with omega1' = 0:
	 * K d/dt(omega1 - omega2) = -K domega2, plus K zc (omega1 - omega2). */
	return k_n_s2_per_rad * -domega2_meas_rad_s2 +
	       k_n_s2_per_rad * zc_per_s * (omega1_rad_s - omega2_meas_rad_s);
}

void ctl_feedback_init(struct ctl_feedback *fb)
{
	fb->alpha = 0;
	fb->raw_n = 0;
	fb->corr_n = 0;
}

void ctl_feedback_fade(struct ctl_feedback *fb, bool on, double fade_s, double dt_s)
{
	double target = on ? 1.0 : 0.0;
	if (fade_s <= 0)
		fb->alpha = target;
	else
		fb->alpha = ctl_clamp(ctl_slew(fb->alpha, target, dt_s / fade_s), 0.0, 1.0);
}

double ctl_feedback_step(struct ctl_feedback *fb, bool settled, double k_n_s2_per_rad,
			 double zc_per_s, double omega1_rad_s, double omega2_meas_rad_s,
			 double domega2_meas_rad_s2)
{
	if (settled) /* else the last law value fades: nothing frozen enters the law */
		fb->raw_n = ctl_feedback_law(k_n_s2_per_rad, zc_per_s, omega1_rad_s,
					     omega2_meas_rad_s, domega2_meas_rad_s2);
	fb->corr_n = fb->alpha * fb->raw_n;
	return fb->corr_n;
}

double ctl_wob_reference(double setpoint_n, double corr_n, double wob_min_n, double wob_max_n,
			 bool *clamped)
{
	double ref = setpoint_n + corr_n;
	double out = ctl_clamp(ref, wob_min_n, wob_max_n);
	*clamped = out != ref;
	return out;
}
