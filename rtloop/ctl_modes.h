/*
 * ctl_modes.h - which mode changes are allowed, and why not.
 *
 * Rules, checked in this order:
 *  1. idle can always be entered (also while tripped)
 *  2. nothing else while a trip is latched
 *  3. re-entering the current mode is a no-op, except sweep: a running
 *     sweep is not restarted (leave sweep mode to abort it)
 *  4. feedback only from wob (the WOB loop settles first, then the
 *     correction fades in)
 *  5. the channels the mode needs must be fresh: open-loop, wob and sweep
 *     need servo, load cell and stepper; feedback also the down-hole sensor
 *  6. wob, feedback and sweep feed toward the rock: refused while the
 *     carriage is at its lower limit (switch or pos_max)
 *
 * Invariant: pure; the reason is a static sentence naming what is in the
 * way and what to do.
 */
#ifndef RTRIG_RTLOOP_CTL_MODES_H
#define RTRIG_RTLOOP_CTL_MODES_H

#include <stdbool.h>
#include <stdint.h>

#include "rtloop/ctl_types.h"

struct ctl_mode_ctx {
	enum ctl_mode from;
	bool tripped;
	bool sweep_running;
	bool at_lower_limit;
	bool downhole_settled;   /* ctl_downhole_settled(): the law's inputs are all real */
	enum ctl_fresh chan[CTL_CHAN_COUNT];
};

struct ctl_verdict {
	enum ctl_refusal result;
	const char *reason;
};

/* Bit (1 << channel) for each channel mode m needs fresh. */
uint32_t ctl_mode_needs(enum ctl_mode m);

struct ctl_verdict ctl_mode_check(const struct ctl_mode_ctx *x, enum ctl_mode to);

#endif
