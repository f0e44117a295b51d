/*
 * offline_config.c - the rig's configuration: every module's sections
 * (plant, controller, rtloop and bus, the drivers, the emulator) loaded
 * from one file in one pass so that a key two modules share ([rig]) sets
 * both, then the cross-checks.
 */
#include <stdio.h>

#include "tools/rigsim/offline.h"

size_t offline_schemas(struct offline_config *c, struct cfg_schema out[OFFLINE_NSCHEMAS])
{
	size_t n = plant_params_schemas(&c->plant, out);
	out[n++] = ctl_params_schema(&c->ctl);
	n += rtl_sections_schemas(&c->rtl, out + n);
	out[n++] = xbeed_schema(&c->xbeed);
	out[n++] = stepperd_schema(&c->stepperd);
	out[n++] = servod_schema(&c->servod);
	out[n++] = loadcelld_schema(&c->loadcelld);
	out[n++] = emu_schema(&c->emu);
	return n;
}

int offline_config_load(struct offline_config *c, const char *path, const char *const *ov,
			size_t nov, char err[CFG_ERR_MAX])
{
	struct cfg_schema s[OFFLINE_NSCHEMAS];
	size_t n = offline_schemas(c, s);
	if (cfg_load(path, s, n, ov, nov, err) < 0)
		return -1;
	char perr[PLANT_ERR_MAX];
	if (plant_params_check(&c->plant, perr) < 0) {
		snprintf(err, CFG_ERR_MAX, "%s: %s", path ? path : "defaults", perr);
		return -1;
	}
	const char *why = ctl_params_check(&c->ctl);
	if (!why)
		why = xbeed_params_check(&c->xbeed);
	if (!why)
		why = stepperd_params_check(&c->stepperd);
	if (!why)
		why = servod_params_check(&c->servod);
	if (!why)
		why = loadcelld_params_check(&c->loadcelld);
	if (!why)
		why = emu_params_check(&c->emu);
	if (why) {
		snprintf(err, CFG_ERR_MAX, "%s: %s", path ? path : "defaults", why);
		return -1;
	}
	return 0;
}
