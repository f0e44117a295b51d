/*
 * xbeed_main.c - the xbeed command line: `xbeed -c FILE [--set ...]
 * [--dump-config]`. The whole rig configuration is loaded and validated
 * with every program's schemas (tools/rigsim/offline.h) before anything is
 * opened; xbeed uses [xbeed] and bus.instance / bus.group.
 *
 * Exit status: 0 stopped by SIGTERM/SIGINT (or --help, --dump-config);
 * 1 a runtime failure; 2 a usage or configuration error, or a refusal to
 * run degraded (nothing was started).
 */
#include <stdio.h>
#include <string.h>

#include "drivers/xbee/xbeed_daemon.h"
#include "rtloop/rt_cli.h"
#include "rtloop/rt_group.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tools/rigsim/offline.h"


static void usage(FILE *f)
{
	fputs("usage: xbeed -c FILE [--set section.key=value ...]\n"
	      "       xbeed --dump-config [-c FILE] [--set ...]\n"
	      "\n"
	      "Reads the down-hole sensor's XBee API frames from a serial port and publishes\n"
	      "each sample on the bus channel \"xbee\" (/<bus.instance>.xbee).\n"
	      "\n"
	      "  -c, --config FILE  the rig's configuration (config/sim.ini); [xbeed] and [bus]\n"
	      "                     are xbeed's, every other section is checked too\n"
	      "  --set S.K=V        override one key after the file (repeatable)\n"
	      "  --dump-config      print every key with its unit, range and value, and exit\n"
	      "  -h, --help         this text\n"
	      "\n"
	      "Keys: xbeed.device, baud, api_mode (1 or 2), no_data_s, heartbeat_s, capacity,\n"
	      "refuse_degraded; bus.instance, bus.group (see config/sim.ini). SIGTERM or SIGINT\n"
	      "stops it (exit 0).\n",
	      f);
}

static struct offline_config cfg;

int main(int argc, char **argv)
{
	struct rt_cli cli;
	int rc = rt_cli_parse(argc, argv, "xbeed", usage, &cli);
	if (rc >= 0)
		return rc;
	const char *config = cli.config;
	char err[CFG_ERR_MAX];
	if (offline_config_load(&cfg, config, cli.sets, cli.nsets, err) < 0) {
		fprintf(stderr, "xbeed: %s\n", err);
		return 2;
	}
	if (cli.dump) {
		struct cfg_schema s[OFFLINE_NSCHEMAS];
		size_t n = offline_schemas(&cfg, s);
		cfg_write(stdout, s, n);
		return fflush(stdout) == 0 ? 0 : 1;
	}
	const char *f = config ? config : "(defaults)";
	const struct rtl_bus_params *bus = &cfg.rtl.bus;
	char name[BUS_NAME_MAX];
	if (bus_format_name(name, bus->instance, CH_XBEE) < 0) {
		fprintf(stderr,
			"xbeed: %s: bus.instance: \"%s\": letters, digits, '-' and '_' only, and "
			"short enough for \"/<instance>.%s\" to fit %d bytes\n",
			f, bus->instance, CH_XBEE, BUS_NAME_MAX);
		return 2;
	}
	struct xbeed_opts o = { .p = &cfg.xbeed, .instance = bus->instance, .bus_gid = (gid_t)-1 };
	if (rt_group_of_key(f, "bus.group", bus->group, &o.bus_gid, err, sizeof err) < 0) {
		fprintf(stderr, "xbeed: %s\n", err);
		return 2;
	}
	return xbeed_daemon_run(&o);
}
