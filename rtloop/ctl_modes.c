/*
 * ctl_modes.c - mode transition rules (see ctl_modes.h).
 */
#include "rtloop/ctl_modes.h"

#define CH(c) (1u << (c))

static const uint32_t needs[CTL_MODE_COUNT] = {
	[CTL_MODE_IDLE] = 0,
	[CTL_MODE_OPEN_LOOP] = CH(CTL_CHAN_SERVO) | CH(CTL_CHAN_LOADCELL) | CH(CTL_CHAN_STEPPER),
	[CTL_MODE_WOB] = CH(CTL_CHAN_SERVO) | CH(CTL_CHAN_LOADCELL) | CH(CTL_CHAN_STEPPER),
	[CTL_MODE_FEEDBACK] = CH(CTL_CHAN_XBEE) | CH(CTL_CHAN_SERVO) | CH(CTL_CHAN_LOADCELL) |
			      CH(CTL_CHAN_STEPPER),
	[CTL_MODE_SWEEP] = CH(CTL_CHAN_SERVO) | CH(CTL_CHAN_LOADCELL) | CH(CTL_CHAN_STEPPER),
};

static const char *const chan_reason[CTL_CHAN_COUNT][2] = {
	[CTL_CHAN_XBEE] = { "the mode needs the down-hole sensor channel (xbee), which is stale",
			    "the mode needs the down-hole sensor channel (xbee), which is dead" },
	[CTL_CHAN_SERVO] = { "the mode needs the top-drive channel (servo), which is stale",
			     "the mode needs the top-drive channel (servo), which is dead" },
	[CTL_CHAN_LOADCELL] = { "the mode needs the load-cell channel, which is stale",
				"the mode needs the load-cell channel, which is dead" },
	[CTL_CHAN_STEPPER] = { "the mode needs the feed channel (stepper), which is stale",
			       "the mode needs the feed channel (stepper), which is dead" },
};

uint32_t ctl_mode_needs(enum ctl_mode m)
{
	return (unsigned)m < CTL_MODE_COUNT ? needs[m] : 0;
}

static struct ctl_verdict verdict(enum ctl_refusal r, const char *why)
{
	return (struct ctl_verdict){ .result = r, .reason = why };
}

struct ctl_verdict ctl_mode_check(const struct ctl_mode_ctx *x, enum ctl_mode to)
{
	if ((unsigned)to >= CTL_MODE_COUNT)
		return verdict(CTL_REFUSED_BAD_REQUEST, "unknown mode");
	if (to == CTL_MODE_IDLE)
		return verdict(CTL_OK, "accepted");
	if (x->tripped)
		return verdict(CTL_REFUSED_TRIPPED, "a safety trip is latched: reset it first");
	if (to == x->from) {
		if (to == CTL_MODE_SWEEP && x->sweep_running)
			return verdict(CTL_REFUSED_SWEEP,
				       "a sweep is already running: leave sweep mode to abort it");
		if (to != CTL_MODE_SWEEP)
			return verdict(CTL_OK, "already in this mode");
	}
	if (to == CTL_MODE_FEEDBACK && x->from != CTL_MODE_WOB)
		return verdict(CTL_REFUSED_TRANSITION,
			       "feedback mode is entered from wob mode only: settle the WOB loop "
			       "first");
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		if ((needs[to] & CH(ch)) && x->chan[ch] != CTL_FRESH)
			return verdict(CTL_REFUSED_CHANNEL,
				       chan_reason[ch][x->chan[ch] == CTL_DEAD ? 1 : 0]);
	if (to == CTL_MODE_FEEDBACK && !x->downhole_settled)
		return verdict(CTL_REFUSED_CHANNEL,
			       "the down-hole samples are not yet through the telemetry (delay + "
			       "hold) since the sensor channel became fresh: the law would use "
			       "values from before it; try again in a moment");
	if (x->at_lower_limit && to != CTL_MODE_OPEN_LOOP)
		return verdict(CTL_REFUSED_AT_LIMIT,
			       "the carriage is at its lower limit: retract it in open-loop first");
	return verdict(CTL_OK, "accepted");
}
