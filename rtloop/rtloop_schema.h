/*
 * rtloop_schema.h - the schema tables of rtloop's sections of the rig's
 * INI files: [rtloop] (the control thread, the device channels' staleness
 * windows, the control socket) and [bus] (instance, group, capacities).
 *
 * Standalone (it needs only cfg.h), so that every program that reads the
 * rig's files can validate these sections too: a file is checked the same
 * way by every program (rtloop/cfg.h), and a program that does not know a
 * section refuses it as unknown.
 *
 * Invariant: these tables hold the only copy of every default, unit and
 * range of [rtloop] and [bus]; config/sim.ini documents them.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_SCHEMA_H
#define RTRIG_RTLOOP_RTLOOP_SCHEMA_H

#include <stdbool.h>

#include "rtloop/cfg.h"
#include "rtloop/ctl_types.h"

#define RTL_PATH_MAX 108 /* sun_path */
#define RTL_NAME_MAX 41  /* instance and group names */

/* [rtloop] */
struct rtloop_params {
	int priority;             /* SCHED_FIFO priority of the control thread */
	int cpu;                  /* CPU to pin it to, -1 for none */
	bool refuse_degraded;     /* exit 2 rather than run without real-time */
	int stack_kib;            /* control thread stack (prefaulted) */
	double attach_timeout_s;  /* wait this long for the device channels */
	double stale_margin_s;    /* added to 3 nominal periods for the default windows */
	double period_s[CTL_CHAN_COUNT]; /* nominal publish period of each device */
	double stale_s[CTL_CHAN_COUNT];  /* staleness window (0: 3 periods + margin) */
	double dead_check_s;      /* how often writer locks are checked (non-RT) */
	double stop_timeout_s;    /* SIGTERM: wait this long for the rig to rest */
	double request_timeout_s; /* a socket request's longest wait for the cycle */
	char socket_path[RTL_PATH_MAX];
	char socket_group[RTL_NAME_MAX]; /* "" = root only */
	int socket_mode;          /* permission bits of the socket file */
};

/* [bus] */
struct rtl_bus_params {
	char instance[RTL_NAME_MAX];
	char group[RTL_NAME_MAX]; /* group of the cmd and ctl segments; "" = ours */
	int cmd_capacity;         /* slots, power of two (rtl_config_load raises them */
	int ctl_capacity;         /* to hold ring_s at the control period) */
	double ring_s;            /* s of records the cmd and ctl rings hold at least */
};

/* Both sections, for programs that only need to accept them. */
struct rtl_sections {
	struct rtloop_params rt;
	struct rtl_bus_params bus;
};

#define RTL_SECTIONS_NSCHEMAS 2

struct cfg_schema rtl_rtloop_schema(struct rtloop_params *p);
struct cfg_schema rtl_bus_schema(struct rtl_bus_params *p);

/* Fills out[0..2) with both tables aimed at *s; returns 2. */
size_t rtl_sections_schemas(struct rtl_sections *s, struct cfg_schema out[RTL_SECTIONS_NSCHEMAS]);

#endif
