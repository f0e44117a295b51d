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
#include "rtloop/rt_cli.h"
#include "rtloop/rt_group.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tools/rigsim/offline.h"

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
	struct rt_cli cli;
	int rc = rt_cli_parse(argc, argv, "loadcelld", usage, &cli);
	if (rc >= 0)
		return rc;
	char err[CFG_ERR_MAX];
	if (offline_config_load(&cfg, cli.config, cli.sets, cli.nsets, err) < 0) {
		fprintf(stderr, "loadcelld: %s\n", err);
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
	if (bus_format_name(name, bus->instance, CH_LOADCELL) < 0) {
		fprintf(stderr,
			"loadcelld: %s: bus.instance: \"%s\": letters, digits, '-' and '_' only, and "
			"short enough for \"/<instance>.%s\" to fit %d bytes\n",
			f, bus->instance, CH_LOADCELL, BUS_NAME_MAX);
		return 2;
	}
	struct loadcelld_opts o = { .p = &cfg.loadcelld, .instance = bus->instance,
				    .bus_gid = (gid_t)-1 };
	if (rt_group_of_key(f, "bus.group", bus->group, &o.bus_gid, err, sizeof err) < 0) {
		fprintf(stderr, "loadcelld: %s\n", err);
		return 2;
	}
	return loadcelld_daemon_run(&o);
}
