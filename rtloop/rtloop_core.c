/*
 * rtloop_core.c - requests, controller step and publication of one control
 * cycle (see rtloop_core.h).
 */
#include <math.h>
#include <string.h>

#include "rtloop/rtloop_core.h"

void rtl_core_ctl_rec(struct ch_ctl_rec *r, uint64_t cycle, const struct ctl_inputs *in,
		      const struct ctl_outputs *o)
{
	uint32_t fresh = 0;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		fresh |= ((uint32_t)in->chan[ch] & 3u) << (2 * ch);
	r->h.t_ns = in->t_ns;
	r->cycle = cycle;
	r->omega1_rad_s = in->omega1_rad_s;
	r->omega2_rad_s = in->omega2_rad_s;
	r->domega2_rad_s2 = in->domega2_rad_s2;
	r->wob_n = in->wob_n;
	r->tob_nm = in->tob_nm;
	r->pos_m = in->pos_m;
	r->chan_fresh = fresh;
	r->limits = (in->limit_lower ? CH_LIMIT_LOWER : 0) | (in->limit_upper ? CH_LIMIT_UPPER : 0);
	r->omega2_held_rad_s = o->omega2_held_rad_s;
	r->omega2_used_rad_s = o->omega2_used_rad_s;
	r->domega2_used_rad_s2 = o->domega2_used_rad_s2;
	r->wob_setpoint_n = o->wob_setpoint_n;
	r->wob_sp_ramped_n = o->wob_sp_ramped_n;
	r->wob_corr_n = o->wob_corr_n;
	r->wob_ref_n = o->wob_ref_n;
	r->wob_ref_delayed_n = o->wob_ref_delayed_n;
	r->feedback_raw_n = o->feedback_raw_n;
	r->feedback_fade = o->feedback_fade;
	r->pi_integrator_m_s = o->pi_integrator_m_s;
	r->omega_setpoint_rad_s = o->omega_setpoint_rad_s;
	r->feed_m_s = o->feed_m_s;
	r->omega_cmd_rad_s = o->omega_cmd_rad_s;
	r->mode = (uint32_t)o->mode;
	r->safety = (uint32_t)o->safety;
	r->cause = (uint32_t)o->cause;
	r->alarms = o->alarms;
	r->conditions = o->conditions;
	r->trips = o->trips;
	r->sss = o->sss_valid ? o->sss : NAN;
	r->sss_tob = o->sss_tob_valid ? o->sss_tob : NAN;
	r->windup_rad = o->windup_rad;
	r->windup_contacts = o->windup_contacts;
	r->sweep_plateau = o->sweep_plateau;
}

void rtl_core_step(struct rtl_core *c, const struct rt_tick *tick, struct ctl_inputs *in)
{
	size_t n = c->mbox ? rtl_mbox_take(c->mbox, c->req, c->req_idx, RTL_MBOX_SLOTS) : 0;
	in->requests = c->req;
	in->n_requests = n;
	ctl_controller_step(c->ctl, in, &c->out);
	if (n)
		rtl_mbox_finish(c->mbox, c->req, c->req_idx, n);
	if (tick->latency_ns > c->latency_max_ns)
		c->latency_max_ns = tick->latency_ns;

	c->cmd = (struct ch_cmd_rec){
		.h.t_ns = in->t_ns,
		.feed_m_s = c->out.feed_m_s,
		.omega_cmd_rad_s = c->out.omega_cmd_rad_s,
		.mode = (uint32_t)c->out.mode,
		.safety = (uint32_t)c->out.safety,
		.cause = (uint32_t)c->out.cause,
		.tare_seq = c->out.tare_seq,
		.cycle = tick->cycle,
	};
	bus_writer_publish(c->cmd_w, &c->cmd, rt_now_ns());

	struct ch_ctl_rec *r = &c->rec;
	rtl_core_ctl_rec(r, tick->cycle, in, &c->out);
	r->wakeup_latency_ns = tick->latency_ns;
	r->overruns = tick->overruns;
	r->wakeup_max_ns = c->latency_max_ns;
	r->rt_flags = c->rt_flags | (tick->fifo ? CH_RT_FIFO : 0);
	r->requests = (uint32_t)n;
	int64_t now = rt_now_ns();
	r->compute_ns = now - tick->wake_ns;
	bus_writer_publish(c->ctl_w, r, now);
}
