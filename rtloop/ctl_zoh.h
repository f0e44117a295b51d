/*
 * ctl_zoh.h - zero-order hold of the down-hole sample (omega2, domega2):
 * the emulated down-hole tool samples its gyro every T and the surface sees
 * that sample until the next one.
 *
 * Invariants
 *  - Sampling instants are t0, t0 + T, t0 + 2T, ... on the controller's
 *    clock (t0 = first step after init or after a period change); a step
 *    at or after an instant latches the latest sensor sample, so the held
 *    value changes at most once per T and never drifts.
 *  - A late step (overrun) latches once and skips the instants it missed;
 *    it never replays them.
 *  - With the hold off (period 0) the output is the input, every step.
 */
#ifndef RTRIG_RTLOOP_CTL_ZOH_H
#define RTRIG_RTLOOP_CTL_ZOH_H

#include <stdbool.h>
#include <stdint.h>

struct ctl_dh_sample {
	double omega2_rad_s;   /* bit speed */
	double domega2_rad_s2; /* bit acceleration */
	uint32_t count;        /* the sensor's sample counter */
	bool valid;            /* taken while the sensor's channel was fresh */
};

struct ctl_zoh {
	int64_t period_ns; /* 0 = off */
	int64_t next_ns;   /* next sampling instant */
	bool primed;       /* next_ns valid */
	struct ctl_dh_sample held;
};

/* period_s <= 0: off. Forgets the sampling clock (next step latches). */
void ctl_zoh_init(struct ctl_zoh *z, double period_s);

/* Returns true when this step latched a new value; *out is the held sample. */
bool ctl_zoh_step(struct ctl_zoh *z, int64_t t_ns, const struct ctl_dh_sample *in,
		  struct ctl_dh_sample *out);

#endif
