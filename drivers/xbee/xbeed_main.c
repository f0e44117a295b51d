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
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "drivers/xbee/xbeed_daemon.h"
#include "rtloop/rt_group.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tools/rigsim/offline.h"

#define MAX_SETS 256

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
	enum { OPT_SET = 256, OPT_DUMP };
	static const struct option opts[] = {
		{ "config", required_argument, NULL, 'c' },
		{ "set", required_argument, NULL, OPT_SET },
		{ "dump-config", no_argument, NULL, OPT_DUMP },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	const char *config = NULL, *sets[MAX_SETS];
	size_t nsets = 0;
	int dump = 0, c;
	while ((c = getopt_long(argc, argv, "c:h", opts, NULL)) != -1) {
		switch (c) {
		case 'c': config = optarg; break;
		case OPT_SET:
			if (nsets == MAX_SETS) {
				fprintf(stderr, "xbeed: more than %d --set options\n", MAX_SETS);
				return 2;
			}
			sets[nsets++] = optarg;
			break;
		case OPT_DUMP: dump = 1; break;
		case 'h': usage(stdout); return 0;
		default: usage(stderr); return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "xbeed: unexpected argument \"%s\"\n", argv[optind]);
		usage(stderr);
		return 2;
	}
	if (!config && !dump) {
		fprintf(stderr, "xbeed: -c FILE is required (the rig's configuration, e.g. "
				"config/sim.ini)\n");
		usage(stderr);
		return 2;
	}
	char err[CFG_ERR_MAX];
	if (offline_config_load(&cfg, config, sets, nsets, err) < 0) {
		fprintf(stderr, "xbeed: %s\n", err);
		return 2;
	}
	if (dump) {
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
	if (bus->group[0] && rt_group_lookup(bus->group, &o.bus_gid) < 0) {
		fprintf(stderr,
			"xbeed: %s: bus.group: no group \"%s\" on this system: create it (groupadd "
			"%s) or change the key\n",
			f, bus->group, bus->group);
		return 2;
	}
	return xbeed_daemon_run(&o);
}
