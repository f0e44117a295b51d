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
#include "shm/bus.h"
#include "shm/channels.h"
#include "tools/rigsim/offline_daemon.h"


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
	gid_t gid;
	int rc = offline_daemon_start(argc, argv, "xbeed", usage, CH_XBEE, &cfg, &gid);
	if (rc >= 0)
		return rc;
	struct xbeed_opts o = { .p = &cfg.xbeed, .instance = cfg.rtl.bus.instance, .bus_gid = gid };
	return xbeed_daemon_run(&o);
}
