/*
 * stepperd_config.c - loading and deriving stepperd's configuration (see
 * stepperd_config.h).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "drivers/stepper/stepperd_config.h"
#include "rtloop/rt_group.h"
#include "shm/bus.h"

static int check(struct stepperd_config *c, const char *path, const char *const *ov, size_t nov,
		 char err[CFG_ERR_MAX])
{
	const struct stepperd_params *p = &c->off.stepperd;
	const char *f = c->path;
	char name[BUS_NAME_MAX];
	char why_buf[CFG_ERR_MAX];
	if (bus_format_name(name, c->off.rtl.bus.instance, CH_STEPPER) < 0) {
		snprintf(why_buf, sizeof why_buf,
			 "bus.instance: \"%s\": letters, digits, '-' and '_' only, and short "
			 "enough for \"/<instance>.%s\" to fit %d bytes",
			 c->off.rtl.bus.instance, CH_STEPPER, BUS_NAME_MAX);
		cfg_explain(err, path, ov, nov, why_buf);
		return -1;
	}
	c->pulse = (struct stepperd_pulse_cfg){
		.dda = {
			.step_m = plant_params_step_m(&c->off.plant.axial),
			.v_max_m_s = p->v_max_m_s,
			.a_max_m_s2 = p->a_max_m_s2,
			.tick_ns = llround(p->tick_s * 1e9),
			.pulse_ns = llround(p->pulse_s * 1e9),
			.dir_setup_ns = llround(p->dir_setup_s * 1e9),
			.dir_hold_ns = llround(p->dir_hold_s * 1e9),
		},
		.enable_active_low = p->enable_active_low,
		.dir_feed_high = p->dir_feed_high,
		.cmd_stale_ns = llround(p->cmd_stale_s * 1e9),
		.publish_ns = llround(p->publish_s * 1e9),
		.limit_release_ns = llround(p->limit_release_s * 1e9),
	};
	const char *why = dda_params_check(&c->pulse.dda);
	double pulse_ticks = fmax(1.0, ceil((double)c->pulse.dda.pulse_ns / (double)c->pulse.dda.tick_ns));
	double max_rate = 1e9 / (2.0 * pulse_ticks * (double)c->pulse.dda.tick_ns);
	if (why && p->v_max_m_s / c->pulse.dda.step_m > max_rate) {
		snprintf(why_buf, sizeof why_buf,
			 "stepperd.v_max_m_s: %s: %g m/s is %.0f microsteps/s of %g m ([axial] "
			 "pitch_m, steps_per_rev, microsteps), stepperd.tick_s = %g s and "
			 "stepperd.pulse_s = %g s allow %.0f: lower the speed or the pulse width",
			 why, p->v_max_m_s, p->v_max_m_s / c->pulse.dda.step_m,
			 c->pulse.dda.step_m, p->tick_s, p->pulse_s, max_rate);
		cfg_explain(err, path, ov, nov, why_buf);
		return -1;
	}
	if (why) {
		snprintf(why_buf, sizeof why_buf, "stepperd: %s", why);
		cfg_explain(err, path, ov, nov, why_buf);
		return -1;
	}
	return rt_group_of_key(f, "bus.group", c->off.rtl.bus.group, &c->bus_gid, err, CFG_ERR_MAX);
}

int stepperd_config_load(struct stepperd_config *c, const char *path, const char *const *ov,
			 size_t nov, char err[CFG_ERR_MAX])
{
	memset(c, 0, sizeof *c);
	snprintf(c->path, sizeof c->path, "%s", path ? path : "(defaults)");
	if (offline_config_load(&c->off, path, ov, nov, err) < 0)
		return -1;
	return check(c, path, ov, nov, err);
}
