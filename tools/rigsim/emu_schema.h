/*
 * emu_schema.h - the [emulator] section of the rig's INI files: rigsim's
 * real-time mode (the emulated rig): its periodic thread, the down-hole
 * sensor's XBee link on a pty, the virtual GPIO chip's limit switches, the
 * devices rigsim plays directly on the bus, and the fault-injection hook
 * the tests use.
 *
 * Invariant: the table in emu_schema.c holds the only copy of each key's
 * default, unit and range; config/sim.ini documents them.
 */
#ifndef RTRIG_RIGSIM_EMU_SCHEMA_H
#define RTRIG_RIGSIM_EMU_SCHEMA_H

#include <stdbool.h>
#include <stdint.h>

#include "rtloop/cfg.h"

enum emu_device {
	EMU_DIRECT = 0, /* rigsim writes the driver's channel itself (no driver) */
	EMU_OFF = 1,    /* not emulated */
	EMU_CAN = 2,    /* emulated on the CAN bus for the driver (servod, loadcelld) */
};
enum emu_limit_fault {
	EMU_LIMIT_OK = 0,       /* switches follow the carriage */
	EMU_LIMIT_STUCK_HIT,    /* the chosen switch reads hit whatever the carriage */
	EMU_LIMIT_STUCK_CLEAR,  /* the chosen switch never reads hit */
	EMU_LIMIT_BOUNCE,       /* the chosen switch makes contact (or breaks it) when the
				 * carriage gets there, then chatters for bounce_s */
};
enum emu_switch { EMU_SWITCH_LOWER = 0, EMU_SWITCH_UPPER = 1, EMU_SWITCH_BOTH = 2 };

struct emu_params {
	int priority;             /* SCHED_FIFO priority of the model's thread */
	int cpu;                  /* CPU to pin it to, -1 for none */
	bool refuse_degraded;
	int stack_kib;
	double duration_s;        /* stop by itself after this long; 0 = on SIGTERM */
	int truth_capacity;       /* slots of the truth ring */
	/* the down-hole sensor */
	char xbee_link[108];      /* symlink created to the pty's slave side */
	int xbee_api_mode;        /* 1 or 2 */
	int xbee_frame_type;      /* index into emu_frame_types */
	int xbee_baud;            /* byte pacing on the pty */
	int xbee_rssi_dbm;        /* RSSI put in 0x80 / 0x81 frames */
	double battery_v;         /* the sensor's battery voltage */
	/* devices played directly on the bus until their wire protocols exist */
	int servo;                /* enum emu_device */
	int loadcell;             /* enum emu_device */
	char can_hub[108];        /* path of the CAN hub rigsim hosts ("" : none) */
	double cmd_stale_s;       /* direct servo: cmd older than this commands 0 */
	/* limit switches: carriage positions where they are hit */
	double limit_lower_m;     /* feed end: hit at or beyond */
	double limit_upper_m;     /* retract end: hit at or behind */
	/* faults */
	int fault_seed;
	double fault_garbage_p;   /* per frame: a burst of garbage before it */
	int fault_garbage_max;    /* longest burst, bytes */
	double fault_checksum_p;  /* per frame: its checksum corrupted */
	double fault_truncate_p;  /* per frame: cut short (the next delimiter ends it) */
	double fault_drop_p;      /* per frame: not sent at all (a radio dropout) */
	int limit_fault;          /* enum emu_limit_fault */
	int limit_fault_switch;   /* enum emu_switch */
	double bounce_s;          /* chatter time of a bouncing switch */
	/* CAN faults, at a time after start (0: never) */
	double fault_drive_at_s;      /* the drive goes to FAULT (EMCY) */
	int fault_drive_code;         /* its error code (0x603F, EMCY) */
	double fault_heartbeat_at_s;  /* the drive stops its heartbeat (and TPDOs) */
	double fault_heartbeat_for_s; /* ... for this long (0: for good) */
	double fault_bus_off_at_s;    /* an error frame: bus-off */
	double fault_can_garbage_hz;  /* random frames on the bus, per second */
	double fault_loadcell_freeze_at_s; /* the load cell repeats its last frame */
};

/* The XBee API identifiers, in the order of the enum's choices. */
extern const uint8_t emu_frame_types[4];

struct cfg_schema emu_schema(struct emu_params *p);

/* Cross-key checks. NULL, or why not. */
const char *emu_params_check(const struct emu_params *p);

#endif
