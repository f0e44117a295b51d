/*
 * servod_schema.h - the [servod] section of the rig's INI files: the CAN
 * interface and node of the top drive's CiA 402 servo, its velocity unit,
 * servod's ramps and timing, heartbeat supervision, SDO and fault-reset
 * policy. rigsim's emulated drive reads the same keys (node, velocity unit,
 * heartbeat), so one file cannot describe two drives.
 *
 * Invariant: the table in servod_schema.c holds the only copy of each key's
 * default, unit and range; config/sim.ini documents them.
 */
#ifndef RTRIG_DRIVERS_SERVO_SERVOD_SCHEMA_H
#define RTRIG_DRIVERS_SERVO_SERVOD_SCHEMA_H

#include <stdbool.h>

#include "rtloop/cfg.h"

struct servod_params {
	char interface[108];      /* "can0", "vcan0" or "hub:PATH" */
	int node;                 /* the drive's CANopen node id */
	double vel_lsb_rad_s;     /* SI value of one unit of 0x60FF / 0x606C */
	double period_s;          /* servod's cycle: RPDO and servo record period */
	double ramp_rad_s2;       /* speed command slew limit (following cmd) */
	double stale_ramp_rad_s2; /* ramp-down on servod's own authority (stale cmd) */
	double cmd_stale_s;       /* cmd older than this (or its writer dead): ramp down */
	int heartbeat_ms;         /* the drive's producer heartbeat time, set by SDO (0x1017) */
	double heartbeat_timeout_s; /* no heartbeat for this long: lost */
	int master_node;          /* servod's own node id: its heartbeat's COB-ID 0x700 + this */
	int master_heartbeat_ms;  /* servod's heartbeat period (0: none, and no consumer) */
	int drive_consumer_ms;    /* the drive's consumer time of it (0x1016.1), 0x6007 = fault */
	int tpdo_ms;              /* the drive's TPDO1 event timer, set by SDO (0x1800.5) */
	double sdo_timeout_s;     /* one SDO request's longest wait */
	int sdo_retries;          /* retries of a timed-out SDO request */
	double fault_reset_s;     /* wait before a fault reset attempt */
	int fault_resets_max;     /* attempts before giving up (0: never reset) */
	int capacity;             /* slots of the servo ring, power of two */
	bool refuse_degraded;     /* exit rather than run without locked memory */
};

struct cfg_schema servod_schema(struct servod_params *p);

/* Cross-key checks. NULL, or why not. */
const char *servod_params_check(const struct servod_params *p);

#endif
