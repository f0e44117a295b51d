/*
 * rtloop_main.c - the rtloop command line: the controller daemon
 * (`rtloop -c FILE`), its latency test (`--latency-test`) and
 * `--dump-config`. The whole configuration file is loaded and validated
 * with every program's schemas before anything else happens.
 *
 * Exit status: 0 done; 1 a runtime failure; 2 a usage or configuration
 * error, or a refusal to run degraded (nothing was started).
 */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/rt_cli.h"
#include "rtloop/rtloop_config.h"
#include "rtloop/rtloop_daemon.h"
#include "rtloop/rtloop_latency.h"

#define MAX_SETS 256

static void usage(FILE *f)
{
	fputs("usage: rtloop -c FILE [--set section.key=value ...]\n"
	      "       rtloop --latency-test [-c FILE] [--period-us N] [--duration S]\n"
	      "              [--priority P] [--cpu C] [--inputs RUN.csv] [--set ...]\n"
	      "       rtloop --dump-config [-c FILE] [--set ...]\n"
	      "\n"
	      "  -c, --config FILE  the rig's configuration (config/sim.ini); [rtloop] and [bus]\n"
	      "                     are rtloop's, every other section is checked too\n"
	      "  --set S.K=V        override one key after the file (repeatable)\n"
	      "  --latency-test     run the control cycle on recorded inputs with the daemon's\n"
	      "                     real-time setup and print the latency summary (cyclictest's\n"
	      "                     terms: histogram, min/avg/max, p50/p99/p99.9, compute time)\n"
	      "  --period-us N      latency test: control period (sets control.period_s)\n"
	      "  --duration S       latency test: run time, s (default 10)\n"
	      "  --priority P       latency test: SCHED_FIFO priority (sets rtloop.priority)\n"
	      "  --cpu C            latency test: CPU to pin to (sets rtloop.cpu)\n"
	      "  --inputs FILE      latency test: inputs from `rigsim --offline --out` (default:\n"
	      "                     60 s recorded from the offline rig before the run)\n"
	      "  --dump-config      print every key with its unit, range and value, and exit\n"
	      "\n"
	      "The control socket's protocol and the config keys are described in README.md\n"
	      "and config/sim.ini.\n",
	      f);
}

static char set_buf[3][64];

int main(int argc, char **argv)
{
	enum { OPT_SET = 256, OPT_LAT, OPT_PERIOD, OPT_DURATION, OPT_PRIO, OPT_CPU, OPT_INPUTS,
	       OPT_DUMP };
	static const struct option opts[] = {
		{ "config", required_argument, NULL, 'c' },
		{ "set", required_argument, NULL, OPT_SET },
		{ "latency-test", no_argument, NULL, OPT_LAT },
		{ "period-us", required_argument, NULL, OPT_PERIOD },
		{ "duration", required_argument, NULL, OPT_DURATION },
		{ "priority", required_argument, NULL, OPT_PRIO },
		{ "cpu", required_argument, NULL, OPT_CPU },
		{ "inputs", required_argument, NULL, OPT_INPUTS },
		{ "dump-config", no_argument, NULL, OPT_DUMP },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	/* room for every --set and the three options that become one each */
	const char *config = NULL, *sets[MAX_SETS + 3];
	const char *period = NULL, *duration = NULL, *prio = NULL, *cpu = NULL;
	size_t nsets = 0;
	int latency = 0, dump = 0, c;
	struct rtl_latency_opts lo = { .duration_s = 10 };
	char q[RT_CLI_QUOTE_SIZE];
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:h", opts, NULL)) != -1) {
		char *end;
		switch (c) {
		case 'c':
			if (rt_cli_once("rtloop", "-c", &config, optarg) < 0)
				return 2;
			break;
		case OPT_SET:
			if (nsets == MAX_SETS) {
				fprintf(stderr, "rtloop: more than %d --set options\n", MAX_SETS);
				return 2;
			}
			sets[nsets++] = optarg;
			break;
		case OPT_LAT: latency = 1; break;
		case OPT_DUMP: dump = 1; break;
		case OPT_INPUTS:
			if (rt_cli_once("rtloop", "--inputs", &lo.inputs, optarg) < 0)
				return 2;
			break;
		case OPT_DURATION:
			if (rt_cli_once("rtloop", "--duration", &duration, optarg) < 0)
				return 2;
			errno = 0;
			lo.duration_s = strtod(optarg, &end);
			if (end == optarg || *end || errno ||
			    !(lo.duration_s > 0 && lo.duration_s <= 86400)) {
				fprintf(stderr, "rtloop: --duration \"%s\": expected seconds in (0, 86400]\n",
					rt_cli_quote(q, optarg));
				return 2;
			}
			break;
		case OPT_PERIOD: {
			if (rt_cli_once("rtloop", "--period-us", &period, optarg) < 0)
				return 2;
			errno = 0;
			long us = strtol(optarg, &end, 10);
			if (end == optarg || *end || errno || us < 10 || us > 100000) {
				fprintf(stderr,
					"rtloop: --period-us \"%s\": expected a whole number of "
					"microseconds in 10..100000\n",
					rt_cli_quote(q, optarg));
				return 2;
			}
			snprintf(set_buf[0], sizeof set_buf[0], "control.period_s=%.6f", (double)us * 1e-6);
			sets[nsets++] = set_buf[0];
			break;
		}
		case OPT_PRIO:
			if (rt_cli_once("rtloop", "--priority", &prio, optarg) < 0)
				return 2;
			snprintf(set_buf[1], sizeof set_buf[1], "rtloop.priority=%.40s", optarg);
			sets[nsets++] = set_buf[1];
			break;
		case OPT_CPU:
			if (rt_cli_once("rtloop", "--cpu", &cpu, optarg) < 0)
				return 2;
			snprintf(set_buf[2], sizeof set_buf[2], "rtloop.cpu=%.40s", optarg);
			sets[nsets++] = set_buf[2];
			break;
		case 'h': usage(stdout); return 0;
		default: return rt_cli_getopt_error("rtloop", c, argv);
		}
	}
	if (optind < argc) {
		fprintf(stderr, "rtloop: unexpected argument \"%s\" (see rtloop --help)\n",
			rt_cli_quote(q, argv[optind]));
		return 2;
	}
	if (!config && !latency && !dump) {
		fprintf(stderr, "rtloop: -c FILE is required (the rig's configuration, e.g. "
				"config/sim.ini; see rtloop --help)\n");
		return 2;
	}
	if ((period || duration || prio || cpu || lo.inputs) && !latency) {
		fprintf(stderr, "rtloop: --period-us, --duration, --priority, --cpu and --inputs "
				"belong to --latency-test (the daemon takes them from -c FILE)\n");
		return 2;
	}
	if (config && rt_cli_input("rtloop", "-c", config) < 0)
		return 2;
	if (lo.inputs && rt_cli_input("rtloop", "--inputs", lo.inputs) < 0)
		return 2;
	static struct rtl_config cfg;
	char err[CFG_ERR_MAX];
	if (rtl_config_load(&cfg, config, sets, nsets, err) < 0) {
		rt_cli_print("rtloop", err);
		return 2;
	}
	if (dump) {
		struct cfg_schema s[RTL_NSCHEMAS];
		size_t n = rtl_schemas(&cfg, s);
		cfg_write(stdout, s, n);
		return fflush(stdout) == 0 ? 0 : 1;
	}
	if (latency)
		return rtl_latency_run(&cfg, &lo);
	return rtl_daemon_run(&cfg);
}
