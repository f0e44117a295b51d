/*
 * dda.c - the step generator (see dda.h).
 */
#include <math.h>
#include <stddef.h>

#include "drivers/stepper/dda.h"

const char *dda_params_check(const struct dda_params *p)
{
	if (!(p->step_m > 0) || !isfinite(p->step_m))
		return "step size must be a positive length";
	if (!(p->v_max_m_s > 0) || !(p->a_max_m_s2 > 0))
		return "speed and acceleration limits must be positive";
	if (p->tick_ns <= 0 || p->pulse_ns < 0 || p->dir_setup_ns < 0 || p->dir_hold_ns < 0)
		return "tick must be positive, pulse width and direction setup and hold not "
		       "negative";
	double ticks = ceil((double)p->pulse_ns / (double)p->tick_ns);
	double max_rate = 1e9 / (2.0 * (ticks < 1 ? 1 : ticks) * (double)p->tick_ns);
	if (p->v_max_m_s / p->step_m > max_rate)
		return "speed limit needs more steps per second than the tick and pulse width allow";
	return NULL;
}

static uint32_t ticks_for(int64_t ns, int64_t tick_ns)
{
	return (uint32_t)((ns + tick_ns - 1) / tick_ns);
}

void dda_init(struct dda *d, const struct dda_params *p, int64_t pos_steps)
{
	*d = (struct dda){ .p = *p, .dir_feed = true, .pos_steps = pos_steps };
	d->pulse_ticks = ticks_for(p->pulse_ns, p->tick_ns);
	if (d->pulse_ticks < 1)
		d->pulse_ticks = 1;
	d->setup_ticks = ticks_for(p->dir_setup_ns, p->tick_ns);
	d->hold_ticks = ticks_for(p->dir_hold_ns, p->tick_ns);
}

void dda_halt(struct dda *d)
{
	d->v_m_s = 0;
	d->phase = 0;
}

void dda_tick(struct dda *d, double v_cmd, struct dda_out *o)
{
	const double dt = (double)d->p.tick_ns * 1e-9;
	if (!isfinite(v_cmd))
		v_cmd = 0;
	if (v_cmd > d->p.v_max_m_s)
		v_cmd = d->p.v_max_m_s;
	if (v_cmd < -d->p.v_max_m_s)
		v_cmd = -d->p.v_max_m_s;
	double dv = d->p.a_max_m_s2 * dt;
	if (v_cmd > d->v_m_s + dv)
		d->v_m_s += dv;
	else if (v_cmd < d->v_m_s - dv)
		d->v_m_s -= dv;
	else
		d->v_m_s = v_cmd;

	/* direction: only while STEP was already low in the previous tick (so
	 * DIR never moves at a STEP edge) and the hold since the last rising
	 * edge is over; a reversal empties the phase (the partial step
	 * belonged to the other direction) */
	if (d->hold_left)
		d->hold_left--;
	bool want_feed = d->v_m_s > 0 ? true : d->v_m_s < 0 ? false : d->dir_feed;
	if (want_feed != d->dir_feed && !d->step_level && !d->hold_left) {
		d->dir_feed = want_feed;
		d->setup_left = d->setup_ticks + 1; /* this tick's decrement below */
		d->phase = 0;
	}

	/* the pulse in progress */
	if (d->high_left) {
		if (--d->high_left == 0) {
			d->step_level = false;
			d->low_left = d->pulse_ticks;
		}
	} else if (d->low_left) {
		d->low_left--;
	}
	if (d->setup_left)
		d->setup_left--;

	if (want_feed == d->dir_feed)
		d->phase += fabs(d->v_m_s) * dt / d->p.step_m;
	if (d->phase >= 1.0) {
		if (!d->step_level && !d->low_left && !d->setup_left) {
			d->phase -= 1.0;
			d->step_level = true;
			d->high_left = d->pulse_ticks;
			d->hold_left = d->hold_ticks;
			d->pos_steps += d->dir_feed ? 1 : -1;
		} else if (d->phase >= 2.0) {
			/* more than a step behind: the pulse timing cannot keep up */
			d->phase -= 1.0;
			d->late_steps++;
		}
	}
	o->step = d->step_level;
	o->dir_feed = d->dir_feed;
}
