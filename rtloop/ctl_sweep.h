/*
 * ctl_sweep.h - the identification sweep: a staircase of plateaus over top
 * speeds and axial set points (WOB under the PI, or open-loop feed rates),
 * and the plateau table it records.
 *
 * Order: for each axial set point (outer), for each top speed (inner), each
 * evenly spaced from first to last. Per plateau:
 *   RAMP    the controller ramps the set points; waits until they arrive
 *   SETTLE  sweep_settle_s
 *   RECORD  sweep_record_s of samples: mean and sample standard deviation of
 *           omega2 (one per new sensor sample), omega1, WOB and TOB (one per
 *           control step while their channel is fresh), with their counts
 * then the next plateau; after the last, DONE.
 *
 * Invariants
 *  - The table lives in caller storage sized for CTL_SWEEP_MAX_PLATEAUS
 *    rows; a sweep never writes beyond its plateau count.
 *  - A row is `complete` only after its full recording time; an aborted
 *    sweep keeps its completed rows and marks the rest incomplete.
 *  - Statistics use Welford's update (no cancellation in the variance).
 */
#ifndef RTRIG_RTLOOP_CTL_SWEEP_H
#define RTRIG_RTLOOP_CTL_SWEEP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rtloop/ctl_params.h"

enum ctl_sweep_phase {
	CTL_SWEEP_OFF,     /* never started */
	CTL_SWEEP_RAMP,
	CTL_SWEEP_SETTLE,
	CTL_SWEEP_RECORD,
	CTL_SWEEP_DONE,    /* every plateau recorded */
	CTL_SWEEP_ABORTED, /* left early (mode change or trip) */
};

struct ctl_welford {
	uint32_t n;
	double mean, m2;
};

struct ctl_plateau {
	uint32_t index;
	int axial;                /* enum ctl_sweep_axial */
	double omega_sp_rad_s;    /* top speed set point */
	double wob_sp_n;          /* axial = wob: WOB set point (else 0) */
	double feed_sp_m_s;       /* axial = feed: feed rate (else 0) */
	int64_t t_begin_ns, t_end_ns; /* recording interval */
	double omega2_mean_rad_s, omega2_std_rad_s;
	double omega1_mean_rad_s, omega1_std_rad_s;
	double wob_mean_n, wob_std_n;
	double tob_mean_nm, tob_std_nm;
	uint32_t n_omega2, n_omega1, n_load; /* samples behind each mean (WOB and TOB share) */
	bool complete;
};

struct ctl_sweep_sample {
	bool at_target;      /* set points arrived (ramps done, correction faded out) */
	bool omega2_new;     /* a new down-hole sample this step */
	double omega2_rad_s;
	bool omega1_valid;
	double omega1_rad_s;
	bool load_valid;
	double wob_n, tob_nm;
};

struct ctl_sweep {
	struct ctl_plateau *table; /* [CTL_SWEEP_MAX_PLATEAUS] */
	size_t n;                  /* plateaus of the current sweep */
	size_t idx;                /* current plateau */
	double settle_s, record_s;
	enum ctl_sweep_phase phase;
	int64_t t_phase_ns;        /* start of the current phase */
	struct ctl_welford w_omega2, w_omega1, w_wob, w_tob;
};

size_t ctl_sweep_bytes(void);
void ctl_sweep_init(struct ctl_sweep *s, void *mem);
/* Lays out the staircase of c and starts at plateau 0 (RAMP). */
void ctl_sweep_start(struct ctl_sweep *s, const struct ctl_control_params *c, int64_t t_ns);
bool ctl_sweep_running(const struct ctl_sweep *s);
/* Set points of the current plateau. */
double ctl_sweep_omega(const struct ctl_sweep *s);
double ctl_sweep_axial_sp(const struct ctl_sweep *s); /* N or m/s per the axial kind */
int ctl_sweep_axial(const struct ctl_sweep *s);
void ctl_sweep_step(struct ctl_sweep *s, int64_t t_ns, const struct ctl_sweep_sample *in);
void ctl_sweep_abort(struct ctl_sweep *s);

/* Staircase value i of steps from first to last. */
double ctl_sweep_level(double first, double last, int steps, int i);

void ctl_welford_reset(struct ctl_welford *w);
void ctl_welford_add(struct ctl_welford *w, double x);
double ctl_welford_std(const struct ctl_welford *w); /* sample std (n - 1); 0 for n < 2 */

#endif
