/*
 * stepperd_config.h - stepperd's configuration: the whole rig file loaded
 * with every program's schemas (tools/rigsim/offline.h), so one file is
 * refused the same way by all of them, then stepperd's own derivations:
 * the travel per microstep from [axial] (pitch, steps per revolution,
 * microsteps), the step generator's parameters in ns, the bus group.
 *
 * Invariant: a struct stepperd_config that stepperd_config_load() accepted
 * passed every schema and cross-check, and its pulse parameters passed
 * dda_params_check(): nothing is started before that.
 */
#ifndef RTRIG_DRIVERS_STEPPER_STEPPERD_CONFIG_H
#define RTRIG_DRIVERS_STEPPER_STEPPERD_CONFIG_H

#include <sys/types.h>

#include "drivers/stepper/stepperd_pulse.h"
#include "rtloop/cfg.h"
#include "tools/rigsim/offline.h"

struct stepperd_config {
	struct offline_config off;  /* every section; stepperd's own: off.stepperd */
	char path[256];             /* the file, or "(defaults)" */
	struct stepperd_pulse_cfg pulse; /* derived */
	gid_t bus_gid;              /* (gid_t)-1 when bus.group is "" */
};

/*
 * Loads path (NULL: defaults) with "section.key=value" overrides, then the
 * cross-checks. 0, or -1 with err ("file:line: section.key: problem", or
 * "file: section.key: problem" for cross-key problems).
 */
int stepperd_config_load(struct stepperd_config *c, const char *path, const char *const *ov,
			 size_t nov, char err[CFG_ERR_MAX]);

#endif
