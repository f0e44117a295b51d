/*
 * rtctl_main.c - rtctl's entry point: the global options (-c, --instance,
 * --socket), the verb dispatch and `--help` at every level.
 *
 * Invariant: help and usage errors never need the configuration or the
 * rig; the configuration is loaded once, before the verb runs.
 */
#include <stdio.h>
#include <string.h>

#include "rtloop/rt_cli.h"
#include "tools/rtctl/rtctl.h"
#include "tools/rtctl/rtctl_help.h"

struct verb {
	const char *name;
	int (*run)(const struct rtctl *x, int argc, char **argv);
};

static const struct verb verbs[] = {
	{ "status", rtctl_status }, { "mode", rtctl_mode },   { "set", rtctl_set },
	{ "get", rtctl_get },       { "estop", rtctl_estop }, { "reset", rtctl_reset },
	{ "tare", rtctl_tare },
	{ "latency", rtctl_latency }, { "record", rtctl_record }, { "sweep", rtctl_sweep },
	{ "run", rtctl_run },
};

static int usage(const char *msg, const char *arg)
{
	char q[RT_CLI_QUOTE_SIZE];
	fprintf(stderr, "rtctl: %s%s%s%s (rtctl --help)\n", msg, arg ? " \"" : "",
		arg ? rt_cli_quote(q, arg) : "", arg ? "\"" : "");
	return RTCTL_USAGE;
}

int main(int argc, char **argv)
{
	const char *config = NULL, *instance = NULL, *socket = NULL;
	int i = 1;
	for (; i < argc && argv[i][0] == '-'; i++) {
		const char *a = argv[i];
		if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
			fputs(rtctl_help_text(NULL), stdout);
			return RTCTL_OK;
		}
		const char **slot = strcmp(a, "-c") == 0 || strcmp(a, "--config") == 0 ? &config
				    : strcmp(a, "--instance") == 0			 ? &instance
				    : strcmp(a, "--socket") == 0				 ? &socket
											 : NULL;
		if (!slot)
			return usage("unknown option", a);
		if (i + 1 >= argc)
			return usage("option needs a value", a);
		if (rt_cli_once("rtctl", a, slot, argv[++i]) < 0)
			return RTCTL_USAGE;
	}
	if (i >= argc)
		return usage("no verb given", NULL);
	const struct verb *v = NULL;
	for (size_t k = 0; k < sizeof verbs / sizeof verbs[0]; k++)
		if (strcmp(verbs[k].name, argv[i]) == 0)
			v = &verbs[k];
	if (!v)
		return usage("unknown verb", argv[i]);
	if (rtctl_wants_help(argc - i, argv + i)) {
		fputs(rtctl_help_text(v->name), stdout);
		return RTCTL_OK;
	}
	if (config && rt_cli_input("rtctl", "-c", config) < 0)
		return RTCTL_USAGE;
	static struct rtctl x;
	if (rtctl_setup(&x, config, instance, socket) < 0)
		return RTCTL_USAGE;
	return v->run(&x, argc - i, argv + i);
}
