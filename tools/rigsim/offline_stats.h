/*
 * offline_stats.h - the summary of one scenario phase, accumulated from the
 * plant's truth once per control period: bit speed (mean, and stick-slip
 * severity over the controller's sliding window: its mean over every window
 * lying wholly inside the phase, its value at the phase's end and its
 * maximum; a single window's value moves with where the window cuts the
 * stick-slip cycles, the mean does not), WOB and TOB (mean, standard deviation, peak to peak), the
 * largest windup, end-stop contacts, time spent stuck and reversed, trips.
 *
 * Invariants: O(1) per sample (the SSS window is rtloop's ctl_sss over
 * storage the caller preallocates); accumulators use Welford's method so
 * long phases do not lose precision.
 */
#ifndef RTRIG_RIGSIM_OFFLINE_STATS_H
#define RTRIG_RIGSIM_OFFLINE_STATS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rtloop/ctl_sss.h"

#define OFFLINE_MAX_PHASES 64
#define OFFLINE_PHASE_NAME 64
#define OFFLINE_STUCK_RAD_S (2.0 * 3.14159265358979323846 / 60.0) /* 1 RPM */

struct offline_welford {
	uint64_t n;
	double mean, m2, min, max;
};

struct offline_phase {
	char name[OFFLINE_PHASE_NAME];
	double t_begin_s, t_end_s;
	struct offline_welford omega2, wob, tob;
	struct offline_welford sss;  /* windowed SSS of the truth omega2 */
	double sss_end, sss_max;
	bool sss_valid;
	double windup_max_rad;       /* largest |windup| */
	uint64_t stop_contacts;      /* end-stop contacts begun in the phase */
	uint32_t trips;              /* controller trips in the phase */
	double stuck_s, reversed_s;  /* time with |omega2| < 1 RPM, with omega2 < 0 */
};

void offline_welford_add(struct offline_welford *w, double x);
double offline_welford_std(const struct offline_welford *w);

/* Starts a phase at t_s. */
void offline_phase_begin(struct offline_phase *p, const char *name, double t_s);

/* One truth sample (period dt_s) into the phase and the SSS window. */
struct offline_sample {
	int64_t t_ns;
	double omega2_rad_s, wob_n, tob_nm, windup_rad;
};
void offline_phase_add(struct offline_phase *p, struct ctl_sss *w, const struct offline_sample *s,
		       double dt_s);

#endif
