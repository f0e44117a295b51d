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
#include "rtloop/rt_cli.h"
#include "rtloop/rt_group.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tools/rigsim/offline.h"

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
	struct rt_cli cli;
	int rc = rt_cli_parse(argc, argv, "servod", usage, &cli);
	if (rc >= 0)
		return rc;
	char err[CFG_ERR_MAX];
	if (offline_config_load(&cfg, cli.config, cli.sets, cli.nsets, err) < 0) {
		fprintf(stderr, "servod: %s\n", err);
		return 2;
	}
	if (cli.dump) {
		struct cfg_schema s[OFFLINE_NSCHEMAS];
		size_t n = offline_schemas(&cfg, s);
		cfg_write(stdout, s, n);
		return fflush(stdout) == 0 ? 0 : 1;
	}
	const char *f = cli.config ? cli.config : "(defaults)";
	const struct rtl_bus_params *bus = &cfg.rtl.bus;
	char name[BUS_NAME_MAX];
	if (bus_format_name(name, bus->instance, CH_SERVO) < 0) {
		fprintf(stderr,
			"servod: %s: bus.instance: \"%s\": letters, digits, '-' and '_' only, and "
			"short enough for \"/<instance>.%s\" to fit %d bytes\n",
			f, bus->instance, CH_SERVO, BUS_NAME_MAX);
		return 2;
	}
	struct servod_opts o = { .p = &cfg.servod, .instance = bus->instance, .bus_gid = (gid_t)-1 };
	if (rt_group_of_key(f, "bus.group", bus->group, &o.bus_gid, err, sizeof err) < 0) {
		fprintf(stderr, "servod: %s\n", err);
		return 2;
	}
	return servod_daemon_run(&o);
}
