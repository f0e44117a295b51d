/*
 * rtloop_config.h - rtloop's configuration: its own sections [rtloop] and
 * [bus] (rtloop_schema.h), loaded together with every other section of the
 * rig's file (the plant's and the controller's, through
 * tools/rigsim/offline.h) so that one file is validated the same way by
 * every program.
 *
 * Invariants
 *  - A struct rtl_config that rtl_config_load() accepted passed every schema
 *    and every cross-check (plant, controller, rtloop): capacities are powers
 *    of two, windows are at least one period, names fit the bus, groups
 *    exist. Nothing is started before it is accepted.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_CONFIG_H
#define RTRIG_RTLOOP_RTLOOP_CONFIG_H

#include <stdbool.h>
#include <sys/types.h>

#include "rtloop/cfg.h"
#include "rtloop/ctl_types.h"
#include "rtloop/rtloop_schema.h"
#include "tools/rigsim/offline.h"

struct rtl_config {
	struct offline_config off; /* every section; rtloop's own: off.rtl.rt, off.rtl.bus */
	/* derived by rtl_config_load() */
	char path[RTL_PATH_MAX * 2];  /* the file, or "(defaults)" */
	int64_t window_ns[CTL_CHAN_COUNT]; /* effective staleness windows */
	gid_t socket_gid;          /* (gid_t)-1 when socket_group is "" */
	gid_t bus_gid;             /* (gid_t)-1 when bus.group is "" */
};

#define RTL_NSCHEMAS OFFLINE_NSCHEMAS

/* Every schema (plant, controller, rtloop, bus) aimed at *c. */
size_t rtl_schemas(struct rtl_config *c, struct cfg_schema out[RTL_NSCHEMAS]);

/*
 * Loads path (NULL: defaults) with "section.key=value" overrides, then every
 * cross-check. 0, or -1 with err ("file:line: section.key: problem", or
 * "file: section.key: problem" for cross-field problems).
 */
int rtl_config_load(struct rtl_config *c, const char *path, const char *const *ov, size_t nov,
		    char err[CFG_ERR_MAX]);


#endif
