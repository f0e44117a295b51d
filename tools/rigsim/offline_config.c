/*
 * offline_config.c - the rig's configuration: every module's sections
 * (plant, controller, rtloop and bus, the drivers, the emulator) loaded
 * from one file in one pass so that a key two modules share ([rig]) sets
 * both, then the cross-checks.
 */
#include <stdio.h>
#include <string.h>

#include "tools/rigsim/offline.h"

static bool pow2(int n)
{
	return n >= 2 && (n & (n - 1)) == 0;
}

/* [bus] and [rtloop] as every program must judge them (rtloop's daemon
 * adds only what depends on the host: the groups). NULL or the problem. */
static const char *rtl_check(const struct offline_config *c, char *buf, size_t n)
{
	const struct rtl_bus_params *bus = &c->rtl.bus;
	const struct rtloop_params *rt = &c->rtl.rt;
	for (const char *p = bus->instance; *p; p++)
		if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') ||
		      (*p >= '0' && *p <= '9') || *p == '-' || *p == '_')) {
			snprintf(buf, n,
				 "bus.instance: \"%.40s\": letters, digits, '-' and '_' only (the "
				 "channels are /<instance>.<channel>)",
				 bus->instance);
			return buf;
		}
	if (!pow2(bus->cmd_capacity) || !pow2(bus->ctl_capacity)) {
		snprintf(buf, n, "bus.%s: %d is not a power of two",
			 pow2(bus->cmd_capacity) ? "ctl_capacity" : "cmd_capacity",
			 pow2(bus->cmd_capacity) ? bus->ctl_capacity : bus->cmd_capacity);
		return buf;
	}
	if (rt->socket_path[0] != '/') {
		snprintf(buf, n, "rtloop.socket_path: \"%.108s\" is not an absolute path",
			 rt->socket_path);
		return buf;
	}
	const double period = c->ctl.control.period_s;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		double w = rt->stale_s[ch] > 0 ? rt->stale_s[ch]
					       : 3 * rt->period_s[ch] + rt->stale_margin_s;
		if (w < rt->period_s[ch] || w < period) {
			snprintf(buf, n,
				 "rtloop.%s_stale_s: a window of %g s is shorter than the device's "
				 "period or the control period: it would always be stale",
				 ctl_chan_name((enum ctl_chan)ch), w);
			return buf;
		}
	}
	return NULL;
}

size_t offline_schemas(struct offline_config *c, struct cfg_schema out[OFFLINE_NSCHEMAS])
{
	size_t n = plant_params_schemas(&c->plant, out);
	out[n++] = ctl_params_schema(&c->ctl);
	n += rtl_sections_schemas(&c->rtl, out + n);
	out[n++] = xbeed_schema(&c->xbeed);
	out[n++] = stepperd_schema(&c->stepperd);
	out[n++] = servod_schema(&c->servod);
	out[n++] = loadcelld_schema(&c->loadcelld);
	out[n++] = emu_schema(&c->emu);
	return n;
}

int offline_config_load(struct offline_config *c, const char *path, const char *const *ov,
			size_t nov, char err[CFG_ERR_MAX])
{
	struct cfg_schema s[OFFLINE_NSCHEMAS];
	size_t n = offline_schemas(c, s);
	if (cfg_load(path, s, n, ov, nov, err) < 0)
		return -1;
	char perr[PLANT_ERR_MAX];
	if (plant_params_check(&c->plant, perr) < 0) {
		cfg_explain(err, path, ov, nov, perr);
		return -1;
	}
	const char *why = ctl_params_check(&c->ctl);
	if (!why)
		why = xbeed_params_check(&c->xbeed);
	if (!why)
		why = stepperd_params_check(&c->stepperd);
	if (!why)
		why = servod_params_check(&c->servod);
	if (!why)
		why = loadcelld_params_check(&c->loadcelld);
	if (!why)
		why = emu_params_check(&c->emu);
	char buf[CFG_ERR_MAX];
	if (!why)
		why = rtl_check(c, buf, sizeof buf);
	if (why) {
		cfg_explain(err, path, ov, nov, why);
		return -1;
	}
	return 0;
}
