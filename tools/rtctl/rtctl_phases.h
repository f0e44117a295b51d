/*
 * rtctl_phases.h - the summary of a scenario played live (`rtctl run`),
 * phase by phase, in the offline simulator's terms and table
 * (tools/rigsim/offline_stats.h, offline_report.h): every ctl record of the
 * run (what rtloop used: its omega2 through the sensor's frames and xbeed,
 * its WOB and TOB from loadcelld, its windup estimate) accumulated as
 * `rigsim --offline` accumulates the truth, so a live run and its offline
 * twin can be read side by side.
 *
 * Invariants: no record is skipped silently (records lost to lapping are
 * counted and said); the SSS window is the configuration's
 * safety.sss_window_s at its control.period_s.
 */
#ifndef RTRIG_TOOLS_RTCTL_PHASES_H
#define RTRIG_TOOLS_RTCTL_PHASES_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "rtloop/ctl_sss.h"
#include "shm/bus.h"
#include "tools/rigsim/offline.h"
#include "tools/rtctl/rtctl.h"

struct rtctl_phases {
	struct bus_reader *ctl;
	struct ctl_sss w;
	void *mem;
	double period_s;
	int64_t t0_ns;
	double at_s;             /* the current phase's scenario time */
	uint32_t last_trips;
	bool have_trips;
	uint64_t lost;
	int seed;                /* plant.seed: the emulated rig's noise */
	struct offline_result res;
};

/* Attaches the ctl channel from now; the first phase is "start". 0, or -1
 * after printing why. */
int rtctl_phases_open(struct rtctl_phases *p, const struct rtctl *x, int64_t t0_ns);

/* A new phase from now; at_s is its time in the scenario. The phase before
 * is dropped when it holds no record or began at the same scenario time
 * (the "start" before a phase at 0: the records rtloop published while
 * rtctl got to the first event belong to no phase of the scenario). */
void rtctl_phases_begin(struct rtctl_phases *p, const char *name, double at_s);

/* Takes every ctl record published since the last call. */
void rtctl_phases_poll(struct rtctl_phases *p);

/* Prints the table (offline_report_text) and frees. */
void rtctl_phases_close(struct rtctl_phases *p, FILE *out, const char *scenario,
			const char *config);

#endif
