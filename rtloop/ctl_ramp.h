/*
 * ctl_ramp.h - the two primitives every control law here is built from:
 * clamping to a range and rate limiting (slew) toward a target.
 *
 * Invariants: both are pure, branch-only functions; ctl_slew() lands exactly
 * on the target once it is within one step, so "ramp finished" can be tested
 * with ==, and never moves away from the target or past it.
 */
#ifndef RTRIG_RTLOOP_CTL_RAMP_H
#define RTRIG_RTLOOP_CTL_RAMP_H

static inline double ctl_clamp(double x, double lo, double hi)
{
	return x < lo ? lo : x > hi ? hi : x;
}

/* One step from `from` toward `to` by at most max_step (>= 0). */
static inline double ctl_slew(double from, double to, double max_step)
{
	if (to > from + max_step)
		return from + max_step;
	if (to < from - max_step)
		return from - max_step;
	return to;
}

#endif
