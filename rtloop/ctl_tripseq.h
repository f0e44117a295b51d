/*
 * ctl_tripseq.h - the command sequence after a trip: stop the feed and back
 * the bit off to unload it, then ramp the top drive to rest.
 *
 *   BACKOFF  feed -> -backoff_speed (acceleration-limited), top speed held
 *            until retracted backoff_distance, or (backoff_on_unload) WOB
 *            <= backoff_unload_n, or the upper switch / pos_min is reached,
 *            or backoff_timeout_s passed
 *   STOP     feed -> 0 (acceleration-limited), top speed -> 0 at
 *            stop_ramp_rad_s2
 *   DONE     both zero: at rest, the latch may be reset
 *
 * Invariants
 *  - Every phase ends in bounded time (distance, unload, limit or timeout;
 *    then two ramps), so a trip always reaches DONE.
 *  - The feed command never jumps (same acceleration limit as the modes);
 *    the top speed never rises.
 *  - The retracted distance is measured from the carriage position while
 *    the stepper channel is fresh, else integrated from the feed commanded.
 */
#ifndef RTRIG_RTLOOP_CTL_TRIPSEQ_H
#define RTRIG_RTLOOP_CTL_TRIPSEQ_H

#include <stdbool.h>
#include <stdint.h>

#include "rtloop/ctl_params.h"

enum ctl_seq_phase {
	CTL_SEQ_NONE,    /* no trip */
	CTL_SEQ_BACKOFF,
	CTL_SEQ_STOP,
	CTL_SEQ_DONE,
};

struct ctl_tripseq {
	enum ctl_seq_phase phase;
	int64_t t_start_ns;   /* start of the back-off */
	double pos0_m;        /* carriage position at the start */
	bool pos0_valid;
	double retracted_m;   /* integral of the retract commanded */
};

struct ctl_seq_in {
	int64_t t_ns;
	double dt_s;
	double wob_n;
	bool wob_valid;       /* load cell fresh */
	double pos_m;
	bool pos_valid;       /* stepper fresh */
	bool limit_upper;
	double feed_prev_m_s; /* feed command of the previous cycle */
	double omega_prev_rad_s;
};

void ctl_tripseq_init(struct ctl_tripseq *s);
void ctl_tripseq_start(struct ctl_tripseq *s, int64_t t_ns, double pos_m, bool pos_valid);
/* One cycle: the commands to apply. */
void ctl_tripseq_step(struct ctl_tripseq *s, const struct ctl_params *p, const struct ctl_seq_in *in,
		      double *feed_m_s, double *omega_rad_s);
/* Retracted so far (m). */
double ctl_tripseq_retracted(const struct ctl_tripseq *s, const struct ctl_seq_in *in);

#endif
