/*
 * rtctl_config.c - rtctl's configuration: the whole rig file through
 * offline_config_load() (so rtctl refuses a bad file exactly as the daemons
 * do), the bus instance and rtloop's socket path with their command-line
 * overrides, and the staleness window of every channel.
 *
 * Invariant: the device channels' windows are rtloop's own rule
 * (rtloop.<ch>_stale_s, or 3 nominal periods + stale_margin_s), so rtctl
 * calls a channel stale when rtloop does; cmd and ctl use 3 control periods
 * + the margin, truth 3 model steps + the margin.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "rtloop/rt_cli.h"
#include "tools/rtctl/rtctl.h"

static int64_t window_of(double period_s, double margin_s)
{
	return llround((3 * period_s + margin_s) * 1e9);
}

int rtctl_setup(struct rtctl *x, const char *path, const char *instance, const char *socket)
{
	memset(x, 0, sizeof *x);
	const char *file = path;
	if (!file && access(RTCTL_DEFAULT_CONFIG, F_OK) == 0)
		file = RTCTL_DEFAULT_CONFIG;
	char err[CFG_ERR_MAX];
	if (offline_config_load(&x->cfg, file, NULL, 0, err) < 0) {
		rt_cli_print("rtctl", err);
		return -1;
	}
	snprintf(x->config_src, sizeof x->config_src, "%s", file ? file : "built-in defaults");
	snprintf(x->config_path, sizeof x->config_path, "%s", file ? file : "");
	const char *inst = instance ? instance : x->cfg.rtl.bus.instance;
	char name[BUS_NAME_MAX];
	char q[RT_CLI_QUOTE_SIZE];
	if (strlen(inst) >= sizeof x->instance || bus_format_name(name, inst, "loadcell") < 0) {
		fprintf(stderr,
			"rtctl: instance \"%s\": letters, digits, '-' and '_' only, and short enough "
			"for a channel name (bus.instance or --instance)\n",
			rt_cli_quote(q, inst));
		return -1;
	}
	snprintf(x->instance, sizeof x->instance, "%s", inst);
	const char *sock = socket ? socket : x->cfg.rtl.rt.socket_path;
	if (strlen(sock) >= sizeof x->socket_path) {
		fprintf(stderr, "rtctl: socket path \"%s\" is longer than %zu bytes\n",
			rt_cli_quote(q, sock), sizeof x->socket_path - 1);
		return -1;
	}
	snprintf(x->socket_path, sizeof x->socket_path, "%s", sock);
	const struct rtloop_params *rt = &x->cfg.rtl.rt;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		x->window_ns[ch] = rt->stale_s[ch] > 0 ? llround(rt->stale_s[ch] * 1e9)
						       : window_of(rt->period_s[ch], rt->stale_margin_s);
	x->window_ns[RC_CMD] = window_of(x->cfg.ctl.control.period_s, rt->stale_margin_s);
	x->window_ns[RC_CTL] = x->window_ns[RC_CMD];
	x->window_ns[RC_TRUTH] = window_of(x->cfg.plant.sim.step_s, rt->stale_margin_s);
	return 0;
}

_Static_assert((int)RC_XBEE == (int)CTL_CHAN_XBEE && (int)RC_SERVO == (int)CTL_CHAN_SERVO &&
		       (int)RC_LOADCELL == (int)CTL_CHAN_LOADCELL &&
		       (int)RC_STEPPER == (int)CTL_CHAN_STEPPER,
	       "rtctl's device channels are numbered as the controller's");
