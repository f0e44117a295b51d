/*
 * rtloop_config.c - the load of the whole file with every program's
 * schemas, and rtloop's cross-checks (see rtloop_config.h).
 */
#include <errno.h>
#include <grp.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/rt_group.h"
#include "rtloop/rtloop_config.h"
#include "shm/bus.h"

size_t rtl_schemas(struct rtl_config *c, struct cfg_schema out[RTL_NSCHEMAS])
{
	return offline_schemas(&c->off, out); /* [rtloop] and [bus] are among them */
}

static bool pow2(int n)
{
	return n >= 2 && (n & (n - 1)) == 0;
}

static int check(struct rtl_config *c, char err[CFG_ERR_MAX])
{
	const char *f = c->path;
	char name[BUS_NAME_MAX];
	if (bus_format_name(name, c->off.rtl.bus.instance, "loadcell") < 0) {
		snprintf(err, CFG_ERR_MAX,
			 "%s: bus.instance: \"%s\": letters, digits, '-' and '_' only, and short "
			 "enough for \"/<instance>.loadcell\" to fit %d bytes",
			 f, c->off.rtl.bus.instance, BUS_NAME_MAX);
		return -1;
	}
	if (!pow2(c->off.rtl.bus.cmd_capacity) || !pow2(c->off.rtl.bus.ctl_capacity)) {
		snprintf(err, CFG_ERR_MAX, "%s: bus.%s: %d is not a power of two", f,
			 pow2(c->off.rtl.bus.cmd_capacity) ? "ctl_capacity" : "cmd_capacity",
			 pow2(c->off.rtl.bus.cmd_capacity) ? c->off.rtl.bus.ctl_capacity : c->off.rtl.bus.cmd_capacity);
		return -1;
	}
	/* the cmd and ctl rings hold at least bus.ring_s of records at the
	 * control period (a recorder's worst stall): capacities doubled to it */
	struct rtl_bus_params *bus = &c->off.rtl.bus;
	const double slots = bus->ring_s > 0 ? ceil(bus->ring_s / c->off.ctl.control.period_s - 1e-6) : 0;
	if (slots > (1 << 20)) {
		snprintf(err, CFG_ERR_MAX,
			 "%s: bus.ring_s: %g s at control.period_s = %g s is %.0f records, more than "
			 "a ring's %d slots: shorten bus.ring_s",
			 f, bus->ring_s, c->off.ctl.control.period_s, slots, 1 << 20);
		return -1;
	}
	while (bus->cmd_capacity < slots)
		bus->cmd_capacity *= 2;
	while (bus->ctl_capacity < slots)
		bus->ctl_capacity *= 2;
	if (c->off.rtl.rt.socket_path[0] != '/') {
		snprintf(err, CFG_ERR_MAX, "%s: rtloop.socket_path: \"%s\" is not an absolute path",
			 f, c->off.rtl.rt.socket_path);
		return -1;
	}
	double period = c->off.ctl.control.period_s;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		double w = c->off.rtl.rt.stale_s[ch] > 0 ? c->off.rtl.rt.stale_s[ch]
						 : 3 * c->off.rtl.rt.period_s[ch] + c->off.rtl.rt.stale_margin_s;
		if (w < c->off.rtl.rt.period_s[ch] || w < period) {
			snprintf(err, CFG_ERR_MAX,
				 "%s: rtloop.%s_stale_s: a window of %g s is shorter than the "
				 "device's period or the control period: it would always be stale",
				 f, ctl_chan_name((enum ctl_chan)ch), w);
			return -1;
		}
		c->window_ns[ch] = llround(w * 1e9);
	}
	/* a stall the drivers acted on must trip rtloop (ctl_params.h) */
	const double stall = c->off.ctl.safety.stall_trip_s;
	const double drv = fmin(c->off.stepperd.cmd_stale_s, c->off.servod.cmd_stale_s);
	if (stall > drv) {
		snprintf(err, CFG_ERR_MAX,
			 "%s: safety.stall_trip_s: %g s is longer than the drivers' cmd staleness "
			 "(stepperd.cmd_stale_s, servod.cmd_stale_s: %g s): after such a stall they "
			 "have stopped the rig on their own and rtloop would drive on unaware; make it "
			 "at most %g s",
			 f, stall, drv, drv);
		return -1;
	}
	if (rt_group_of_key(f, "rtloop.socket_group", c->off.rtl.rt.socket_group, &c->socket_gid, err,
			    CFG_ERR_MAX) < 0)
		return -1;
	return rt_group_of_key(f, "bus.group", c->off.rtl.bus.group, &c->bus_gid, err, CFG_ERR_MAX);
}

int rtl_config_load(struct rtl_config *c, const char *path, const char *const *ov, size_t nov,
		    char err[CFG_ERR_MAX])
{
	memset(c, 0, sizeof *c);
	snprintf(c->path, sizeof c->path, "%s", path ? path : "(defaults)");
	/* every program's schemas and cross-checks, as every program loads them
	 * (the drivers' too: a file one program refuses, all refuse) */
	if (offline_config_load(&c->off, path, ov, nov, err) < 0)
		return -1;
	return check(c, err);
}
