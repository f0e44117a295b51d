/*
 * loadcelld_main.c - the loadcelld command line: `loadcelld -c FILE
 * [--set ...] [--dump-config]`. The whole rig configuration is loaded and
 * validated with every program's schemas (tools/rigsim/offline.h) before
 * anything is opened; loadcelld uses [loadcelld] and bus.instance /
 * bus.group.
 *
 * Exit status: 0 stopped by SIGTERM/SIGINT (or --help, --dump-config);
 * 1 a runtime failure; 2 a usage or configuration error ("loadcelld:
 * FILE:LINE: key: problem"), or a refusal to run degraded.
 */
#include <stdio.h>

#include "drivers/loadcell/loadcelld_daemon.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tools/rigsim/offline_daemon.h"

static void usage(FILE *f)
{
	fputs("usage: loadcelld -c FILE [--set section.key=value ...]\n"
	      "       loadcelld --dump-config [-c FILE] [--set ...]\n"
	      "\n"
	      "Reads the load cell's CAN frames (force and torque, the layout of [loadcelld]),\n"
	      "tares and judges them, and publishes one record per frame on the bus channel\n"
	      "\"loadcell\" (/<bus.instance>.loadcell).\n"
	      "\n"
	      "  -c, --config FILE  the rig's configuration (config/sim.ini); [loadcelld] and\n"
	      "                     [bus] are loadcelld's, every other section is checked too\n"
	      "  --set S.K=V        override one key after the file (repeatable)\n"
	      "  --dump-config      print every key with its unit, range and value, and exit\n"
	      "  -h, --help         this text\n"
	      "\n"
	      "Keys: loadcelld.interface (can0, vcan0 or hub:PATH), node, cob_id, force_* and\n"
	      "torque_* (the frame layout), period_s, stale_s, wob_max_n, tob_max_nm,\n"
	      "tare_at_start, tare_samples, tare_max_sigma_n, tare_max_sigma_nm, capacity,\n"
	      "refuse_degraded; bus.instance, bus.group (see config/sim.ini).\n"
	      "Signals: SIGUSR1 tares (as a change of cmd.tare_seq does); SIGTERM or SIGINT\n"
	      "stops it (exit 0).\n",
	      f);
}

static struct offline_config cfg;

int main(int argc, char **argv)
{
	gid_t gid;
	int rc = offline_daemon_start(argc, argv, "loadcelld", usage, CH_LOADCELL, &cfg, &gid);
	if (rc >= 0)
		return rc;
	struct loadcelld_opts o = { .p = &cfg.loadcelld, .instance = cfg.rtl.bus.instance,
				    .bus_gid = gid };
	return loadcelld_daemon_run(&o);
}
