/*
 * ctl_supervisor.c - trip conditions, gate, latch, reset and trip log (see
 * ctl_supervisor.h for the rules and invariants).
 */
#include <math.h>
#include <string.h>

#include "rtloop/ctl_supervisor.h"

#define B(c) CTL_CAUSE_BIT(c)

void ctl_supervisor_init(struct ctl_supervisor *s)
{
	memset(s, 0, sizeof *s);
	s->cause = CTL_CAUSE_NONE;
}

uint32_t ctl_supervisor_conditions(const struct ctl_safety_params *p, const struct ctl_sup_in *in,
				   bool windup_contact)
{
	uint32_t c = 0;
	if (in->estop)
		c |= B(CTL_CAUSE_ESTOP);
	if (in->stalled)
		c |= B(CTL_CAUSE_STALL);
	if (in->chan[CTL_CHAN_STEPPER] == CTL_FRESH) {
		bool feeding = in->feed_m_s > 0, retracting = in->feed_m_s < 0;
		if (in->limit_lower && feeding)
			c |= B(CTL_CAUSE_LIMIT_LOWER);
		if (in->limit_upper && retracting)
			c |= B(CTL_CAUSE_LIMIT_UPPER);
		if ((in->pos_m > p->pos_max_m && feeding) || (in->pos_m < p->pos_min_m && retracting))
			c |= B(CTL_CAUSE_TRAVEL);
	}
	if (in->chan[CTL_CHAN_LOADCELL] == CTL_FRESH) {
		if (in->wob_n < p->wob_trip_min_n || in->wob_n > p->wob_trip_max_n)
			c |= B(CTL_CAUSE_WOB);
		if (fabs(in->tob_nm) > p->tob_trip_max_nm)
			c |= B(CTL_CAUSE_TOB);
	}
	if (in->chan[CTL_CHAN_SERVO] == CTL_FRESH && fabs(in->omega1_rad_s) > p->omega1_trip_max_rad_s)
		c |= B(CTL_CAUSE_TOP_SPEED);
	if (p->windup_trip && windup_contact)
		c |= B(CTL_CAUSE_WINDUP);
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		if (in->chan[ch] == CTL_DEAD)
			c |= B(ctl_cause_dead((enum ctl_chan)ch));
		else if (in->chan[ch] != CTL_FRESH)
			c |= B(ctl_cause_stale((enum ctl_chan)ch));
	}
	return c;
}

static uint32_t chan_bits(enum ctl_chan ch)
{
	return B(ctl_cause_dead(ch)) | B(ctl_cause_stale(ch));
}

/* The conditions that keep cause c from being known to be gone: its own,
 * for a channel's loss the channel's other loss too (stale -> dead is not
 * back), and for a value judged on a channel that channel's loss (the
 * value cannot be judged). */
static uint32_t cause_bits(enum ctl_cause c)
{
	uint32_t b = B(c);
	if (c >= CTL_CAUSE_DEAD_XBEE && c <= CTL_CAUSE_DEAD_STEPPER)
		b |= chan_bits((enum ctl_chan)(c - CTL_CAUSE_DEAD_XBEE));
	else if (c >= CTL_CAUSE_STALE_XBEE && c <= CTL_CAUSE_STALE_STEPPER)
		b |= chan_bits((enum ctl_chan)(c - CTL_CAUSE_STALE_XBEE));
	else if (c == CTL_CAUSE_WOB || c == CTL_CAUSE_TOB)
		b |= chan_bits(CTL_CHAN_LOADCELL);
	else if (c == CTL_CAUSE_TOP_SPEED)
		b |= chan_bits(CTL_CHAN_SERVO);
	else if (c == CTL_CAUSE_LIMIT_LOWER || c == CTL_CAUSE_LIMIT_UPPER || c == CTL_CAUSE_TRAVEL)
		b |= chan_bits(CTL_CHAN_STEPPER);
	return b;
}

uint32_t ctl_supervisor_gate(const struct ctl_safety_params *p, enum ctl_mode mode)
{
	uint32_t g = B(CTL_CAUSE_ESTOP) | B(CTL_CAUSE_LIMIT_LOWER) | B(CTL_CAUSE_LIMIT_UPPER) |
		     B(CTL_CAUSE_TRAVEL) | B(CTL_CAUSE_WOB) | B(CTL_CAUSE_TOB) |
		     B(CTL_CAUSE_TOP_SPEED) | B(CTL_CAUSE_WINDUP);
	if (mode != CTL_MODE_IDLE)
		g |= B(CTL_CAUSE_STALL) | chan_bits(CTL_CHAN_SERVO) | chan_bits(CTL_CHAN_LOADCELL) |
		     chan_bits(CTL_CHAN_STEPPER);
	if ((p->xbee_loss == CTL_XBEE_LOSS_TRIP_FEEDBACK && mode == CTL_MODE_FEEDBACK) ||
	    (p->xbee_loss == CTL_XBEE_LOSS_TRIP_ACTIVE && mode != CTL_MODE_IDLE))
		g |= chan_bits(CTL_CHAN_XBEE);
	return g;
}

enum ctl_cause ctl_supervisor_first(uint32_t conditions)
{
	conditions &= ~B(CTL_CAUSE_NONE);
	return conditions ? (enum ctl_cause)__builtin_ctz(conditions) : CTL_CAUSE_NONE;
}

static void track_contact(struct ctl_supervisor *s, const struct ctl_safety_params *p, double w)
{
	double on = p->end_stop_rad - p->windup_margin_rad;
	double off = on - p->windup_release_rad;
	if (!s->contact && fabs(w) >= on) {
		s->contact = true;
		s->contacts++;
	} else if (s->contact && fabs(w) < off) {
		s->contact = false;
	}
}

static void record(struct ctl_supervisor *s, const struct ctl_sup_in *in)
{
	struct ctl_trip_record *r = &s->log[s->ntrips % CTL_TRIP_LOG];
	*r = (struct ctl_trip_record){
		.seq = s->ntrips,
		.t_ns = in->t_ns,
		.cause = s->cause,
		.conditions = s->gated,
		.mode = in->mode,
		.wob_n = in->wob_n,
		.tob_nm = in->tob_nm,
		.omega1_rad_s = in->omega1_rad_s,
		.omega2_rad_s = in->omega2_rad_s,
		.pos_m = in->pos_m,
		.feed_m_s = in->feed_m_s,
		.omega_cmd_rad_s = in->omega_cmd_rad_s,
		.windup_rad = in->windup_rad,
		.limit_lower = in->limit_lower,
		.limit_upper = in->limit_upper,
	};
	memcpy(r->chan, in->chan, sizeof r->chan);
	s->ntrips++;
}

bool ctl_supervisor_step(struct ctl_supervisor *s, const struct ctl_safety_params *p,
			 const struct ctl_sup_in *in, uint32_t *alarms)
{
	track_contact(s, p, in->windup_rad);
	s->raw = ctl_supervisor_conditions(p, in, s->contact);
	s->gated = s->raw & ctl_supervisor_gate(p, in->mode);

	if (s->contact)
		*alarms |= CTL_ALARM_WINDUP_CONTACT;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		if (in->chan[ch] != CTL_FRESH)
			*alarms |= CTL_ALARM_NOTFRESH(ch);
	if (in->chan[CTL_CHAN_STEPPER] == CTL_FRESH &&
	    (in->limit_lower || in->limit_upper || in->pos_m > p->pos_max_m || in->pos_m < p->pos_min_m))
		*alarms |= CTL_ALARM_AT_LIMIT;

	if (s->latched || !s->gated)
		return false;
	s->latched = true;
	s->cause = ctl_supervisor_first(s->gated);
	record(s, in);
	return true;
}

enum ctl_refusal ctl_supervisor_reset(struct ctl_supervisor *s, const struct ctl_safety_params *p,
				      bool sequence_done, enum ctl_cause *persisting,
				      const char **reason)
{
	*persisting = CTL_CAUSE_NONE;
	if (!s->latched) {
		*reason = "no trip latched";
		return CTL_OK;
	}
	if (!sequence_done) {
		*reason = "the trip sequence (back-off, top-drive stop) is still running";
		return CTL_REFUSED_SEQUENCE;
	}
	uint32_t in_way = s->raw & (cause_bits(s->cause) | ctl_supervisor_gate(p, CTL_MODE_IDLE));
	if (in_way) {
		*persisting = ctl_supervisor_first(in_way);
		*reason = ctl_cause_text(*persisting);
		return CTL_REFUSED_PERSISTS;
	}
	s->latched = false;
	s->cause = CTL_CAUSE_NONE;
	*reason = "trip reset";
	return CTL_OK;
}

const struct ctl_trip_record *ctl_supervisor_trip(const struct ctl_supervisor *s, uint32_t seq)
{
	if (seq >= s->ntrips || s->ntrips - seq > CTL_TRIP_LOG)
		return NULL;
	return &s->log[seq % CTL_TRIP_LOG];
}
