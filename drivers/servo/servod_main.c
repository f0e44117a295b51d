/*
 * servod_main.c - the servod command line: `servod -c FILE [--set ...]
 * [--dump-config]`. The whole rig configuration is loaded and validated
 * with every program's schemas (tools/rigsim/offline.h) before anything is
 * opened; servod uses [servod] and bus.instance / bus.group.
 *
 * Exit status: 0 stopped by SIGTERM/SIGINT (or --help, --dump-config);
 * 1 a runtime failure; 2 a usage or configuration error ("servod:
 * FILE:LINE: key: problem"), or a refusal to run degraded.
 */
#include <stdio.h>

#include "drivers/servo/servod_daemon.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tools/rigsim/offline_daemon.h"

static void usage(FILE *f)
{
	fputs("usage: servod -c FILE [--set section.key=value ...]\n"
	      "       servod --dump-config [-c FILE] [--set ...]\n"
	      "\n"
	      "The top drive's CANopen master: brings the CiA 402 drive (servod.node on\n"
	      "servod.interface: can0, vcan0 or hub:PATH) to operation enabled in profile\n"
	      "velocity mode, follows rtloop's speed command (channel cmd) with the ramp\n"
	      "servod.ramp_rad_s2 and publishes the drive (channel servo). A stale command,\n"
	      "a lost heartbeat or a bus-off ramps the drive to 0 on servod's own authority.\n"
	      "\n"
	      "  -c, --config FILE  the rig's configuration (config/sim.ini); [servod] and [bus]\n"
	      "                     are servod's, every other section is checked too\n"
	      "  --set S.K=V        override one key after the file (repeatable)\n"
	      "  --dump-config      print every key with its unit, range and value, and exit\n"
	      "  -h, --help         this text\n"
	      "\n"
	      "SIGTERM or SIGINT ramps the drive to 0, disables it (shutdown), puts it in NMT\n"
	      "pre-operational and exits 0.\n",
	      f);
}

static struct offline_config cfg;

int main(int argc, char **argv)
{
	gid_t gid;
	int rc = offline_daemon_start(argc, argv, "servod", usage, CH_SERVO, &cfg, &gid);
	if (rc >= 0)
		return rc;
	struct servod_opts o = { .p = &cfg.servod, .instance = cfg.rtl.bus.instance, .bus_gid = gid };
	return servod_daemon_run(&o);
}
