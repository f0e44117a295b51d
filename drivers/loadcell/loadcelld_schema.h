/*
 * loadcelld_schema.h - the [loadcelld] section of the rig's INI files: the
 * CAN interface, the load cell's frame layout (drivers/loadcell/lc_frame.h),
 * over-range limits, staleness, and tare. rigsim's emulated load cell reads
 * the same layout, so one file cannot describe two sensors.
 *
 * Invariant: the table in loadcelld_schema.c holds the only copy of each
 * key's default, unit and range; config/sim.ini documents them.
 */
#ifndef RTRIG_DRIVERS_LOADCELL_LOADCELLD_SCHEMA_H
#define RTRIG_DRIVERS_LOADCELL_LOADCELLD_SCHEMA_H

#include <stdbool.h>

#include "drivers/loadcell/lc_frame.h"
#include "rtloop/cfg.h"

struct loadcelld_params {
	char interface[108];      /* "can0", "vcan0" or "hub:PATH" */
	int node;                 /* node id: the default COB-ID is its TPDO1 */
	int cob_id;               /* 11-bit identifier; 0: TPDO1 of node (0x180 + node) */
	int force_offset, force_bytes;
	bool force_signed, force_big_endian;
	double force_lsb_n;       /* N per count */
	int torque_offset, torque_bytes;
	bool torque_signed, torque_big_endian;
	double torque_lsb_nm;     /* N*m per count */
	double period_s;          /* the sensor's nominal frame period */
	double stale_s;           /* no frame for this long: stale (flagged) */
	double wob_max_n;         /* |tared force| beyond this: over range */
	double tob_max_nm;        /* |tared torque| beyond this: over range */
	bool tare_at_start;       /* tare on the first samples after start */
	int tare_samples;         /* samples averaged by a tare */
	double tare_max_sigma_n;  /* a tare whose force spread exceeds this is rejected */
	double tare_max_sigma_nm; /* ... torque spread */
	int capacity;             /* slots of the loadcell ring, power of two */
	bool refuse_degraded;
};

struct cfg_schema loadcelld_schema(struct loadcelld_params *p);

/* Cross-key checks, including the layout's (lc_layout_check). NULL, or why not. */
const char *loadcelld_params_check(const struct loadcelld_params *p);

/* The frame layout the keys describe. */
void loadcelld_layout(const struct loadcelld_params *p, struct lc_layout *l);

#endif
