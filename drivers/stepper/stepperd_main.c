/*
 * stepperd_main.c - the stepperd command line: the stepper driver daemon
 * (`stepperd -c FILE`) and `--dump-config`. The whole configuration file
 * is loaded and validated with every program's schemas before anything
 * else happens.
 *
 * Exit status: 0 done; 1 a runtime failure; 2 a usage or configuration
 * error, or a refusal to run degraded (nothing was started).
 */
#include <stdio.h>
#include <stdlib.h>

#include "rtloop/rt_cli.h"
#include "drivers/stepper/stepperd_config.h"
#include "drivers/stepper/stepperd_daemon.h"


static void usage(FILE *f)
{
	fputs("usage: stepperd -c FILE [--set section.key=value ...]\n"
	      "       stepperd --dump-config [-c FILE] [--set ...]\n"
	      "\n"
	      "The lead screw's stepper driver: STEP/DIR/ENABLE and the two limit switches\n"
	      "through libgpiod (stepperd.gpio = hw) or rigsim's virtual chip (virtual); it\n"
	      "follows rtloop's feed command (channel cmd) and publishes the carriage\n"
	      "(channel stepper). A stale command stops the feed on stepperd's own authority.\n"
	      "\n"
	      "  -c, --config FILE  the rig's configuration (config/sim.ini); [stepperd] is\n"
	      "                     stepperd's, [axial] gives the travel per microstep, [bus]\n"
	      "                     the instance; every other section is checked too\n"
	      "  --set S.K=V        override one key after the file (repeatable)\n"
	      "  --dump-config      print every key with its unit, range and value, and exit\n"
	      "  -h, --help         this text\n",
	      f);
}

int main(int argc, char **argv)
{
	struct rt_cli cli;
	int rc = rt_cli_parse(argc, argv, "stepperd", usage, &cli);
	if (rc >= 0)
		return rc;
	const char *config = cli.config;
	static struct stepperd_config cfg;
	char err[CFG_ERR_MAX];
	if (stepperd_config_load(&cfg, config, cli.sets, cli.nsets, err) < 0) {
		rt_cli_print("stepperd", err);
		return 2;
	}
	if (cli.dump) {
		struct cfg_schema s[OFFLINE_NSCHEMAS];
		size_t n = offline_schemas(&cfg.off, s);
		cfg_write(stdout, s, n);
		return fflush(stdout) == 0 ? 0 : 1;
	}
	return stepperd_daemon_run(&cfg);
}
