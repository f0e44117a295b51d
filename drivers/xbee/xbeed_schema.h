/*
 * xbeed_schema.h - the [xbeed] section of the rig's INI files: xbeed's
 * serial port, API mode and timing. Standalone (it needs only cfg.h) so that
 * every program validates the section the same way (tools/rigsim/offline.h
 * holds the one list of sections).
 *
 * Invariant: the table in xbeed_schema.c holds the only copy of each key's
 * default, unit and range; config/sim.ini documents them.
 */
#ifndef RTRIG_DRIVERS_XBEE_XBEED_SCHEMA_H
#define RTRIG_DRIVERS_XBEE_XBEED_SCHEMA_H

#include <stdbool.h>

#include "rtloop/cfg.h"

struct xbeed_params {
	char device[256];       /* serial device (or the emulator's pty link) */
	int baud;               /* line speed */
	int api_mode;           /* 1 (unescaped) or 2 (escaped) */
	double no_data_s;       /* link_state "no data" after this long without a sample */
	double heartbeat_s;     /* heartbeat refresh period while idle */
	int capacity;           /* slots of the xbee ring, power of two */
	bool refuse_degraded;   /* exit rather than run without locked memory */
};

struct cfg_schema xbeed_schema(struct xbeed_params *p);

/* Cross-key checks (a baud rate termios has). NULL, or why not. */
const char *xbeed_params_check(const struct xbeed_params *p);

#endif
