/*
 * rt_cli.c - the daemons' shared command line (see rt_cli.h).
 */
#include <getopt.h>
#include <string.h>

#include "rtloop/rt_cli.h"

int rt_cli_parse(int argc, char **argv, const char *prog, void (*usage)(FILE *f),
		 struct rt_cli *o)
{
	enum { OPT_SET = 256, OPT_DUMP };
	static const struct option opts[] = {
		{ "config", required_argument, NULL, 'c' },
		{ "set", required_argument, NULL, OPT_SET },
		{ "dump-config", no_argument, NULL, OPT_DUMP },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	memset(o, 0, sizeof *o);
	int c;
	optind = 1;
	while ((c = getopt_long(argc, argv, "c:h", opts, NULL)) != -1) {
		switch (c) {
		case 'c': o->config = optarg; break;
		case OPT_SET:
			if (o->nsets == RT_CLI_MAX_SETS) {
				fprintf(stderr, "%s: more than %d --set options\n", prog, RT_CLI_MAX_SETS);
				return 2;
			}
			o->sets[o->nsets++] = optarg;
			break;
		case OPT_DUMP: o->dump = true; break;
		case 'h': usage(stdout); return 0;
		default: usage(stderr); return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "%s: unexpected argument \"%s\"\n", prog, argv[optind]);
		usage(stderr);
		return 2;
	}
	if (!o->config && !o->dump) {
		fprintf(stderr, "%s: -c FILE is required (the rig's configuration, e.g. "
				"config/sim.ini)\n",
			prog);
		usage(stderr);
		return 2;
	}
	return -1;
}
