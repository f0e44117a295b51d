/*
 * offline_daemon.c - a driver daemon's command line and configuration (see
 * offline_daemon.h).
 */
#include "rtloop/rt_cli.h"
#include "rtloop/rt_group.h"
#include "shm/bus.h"
#include "tools/rigsim/offline_daemon.h"

int offline_daemon_start(int argc, char **argv, const char *prog, void (*usage)(FILE *f),
			 const char *channel, struct offline_config *cfg, gid_t *bus_gid)
{
	struct rt_cli cli;
	int rc = rt_cli_parse(argc, argv, prog, usage, &cli);
	if (rc >= 0)
		return rc;
	char err[CFG_ERR_MAX];
	if (offline_config_load(cfg, cli.config, cli.sets, cli.nsets, err) < 0) {
		rt_cli_print(prog, err);
		return 2;
	}
	if (cli.dump) {
		struct cfg_schema s[OFFLINE_NSCHEMAS];
		size_t n = offline_schemas(cfg, s);
		cfg_write(stdout, s, n);
		return fflush(stdout) == 0 ? 0 : 1;
	}
	const char *f = cli.config ? cli.config : "(defaults)";
	const struct rtl_bus_params *bus = &cfg->rtl.bus;
	char name[BUS_NAME_MAX];
	if (bus_format_name(name, bus->instance, channel) < 0) {
		char qf[RT_CLI_QUOTE_SIZE], qi[RT_CLI_QUOTE_SIZE];
		fprintf(stderr,
			"%s: %s: bus.instance: \"%s\": letters, digits, '-' and '_' only, and short "
			"enough for \"/<instance>.%s\" to fit %d bytes\n",
			prog, rt_cli_quote(qf, f), rt_cli_quote(qi, bus->instance), channel,
			BUS_NAME_MAX);
		return 2;
	}
	if (rt_group_of_key(f, "bus.group", bus->group, bus_gid, err, sizeof err) < 0) {
		rt_cli_print(prog, err);
		return 2;
	}
	return -1;
}
