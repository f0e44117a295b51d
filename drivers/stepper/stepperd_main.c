/*
 * stepperd_main.c - the stepperd command line: the stepper driver daemon
 * (`stepperd -c FILE`) and `--dump-config`. The whole configuration file
 * is loaded and validated with every program's schemas before anything
 * else happens.
 *
 * Exit status: 0 done; 1 a runtime failure; 2 a usage or configuration
 * error, or a refusal to run degraded (nothing was started).
 */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>

#include "drivers/stepper/stepperd_config.h"
#include "drivers/stepper/stepperd_daemon.h"

#define MAX_SETS 256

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
				fprintf(stderr, "stepperd: more than %d --set options\n", MAX_SETS);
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
		fprintf(stderr, "stepperd: unexpected argument \"%s\"\n", argv[optind]);
		usage(stderr);
		return 2;
	}
	if (!config && !dump) {
		fprintf(stderr, "stepperd: -c FILE is required (the rig's configuration, e.g. "
				"config/sim.ini)\n");
		usage(stderr);
		return 2;
	}
	static struct stepperd_config cfg;
	char err[CFG_ERR_MAX];
	if (stepperd_config_load(&cfg, config, sets, nsets, err) < 0) {
		fprintf(stderr, "stepperd: %s\n", err);
		return 2;
	}
	if (dump) {
		struct cfg_schema s[OFFLINE_NSCHEMAS];
		size_t n = offline_schemas(&cfg.off, s);
		cfg_write(stdout, s, n);
		return fflush(stdout) == 0 ? 0 : 1;
	}
	return stepperd_daemon_run(&cfg);
}
