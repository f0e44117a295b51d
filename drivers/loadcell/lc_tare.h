/*
 * lc_tare.h - taring the load cell: on request, average the next N samples
 * of force and torque and take them as zero, unless the samples are too
 * noisy (standard deviation above a limit), which rejects the tare and keeps
 * the previous offsets. Also over-range judgement on the tared values.
 *
 * Invariants: offsets change only when a whole, quiet tare completes; a
 * tare in progress does not change the published values; O(1) per sample.
 */
#ifndef RTRIG_DRIVERS_LOADCELL_TARE_H
#define RTRIG_DRIVERS_LOADCELL_TARE_H

#include <stdbool.h>
#include <stdint.h>

struct lc_tare_params {
	uint32_t samples;        /* N */
	double max_std_force_n;  /* reject above this noise */
	double max_std_torque_nm;
	double range_force_n;    /* |tared force| above this: over range */
	double range_torque_nm;
};

enum lc_tare_state { LC_TARE_NONE, LC_TARE_RUNNING, LC_TARE_DONE, LC_TARE_REJECTED };

struct lc_tare {
	struct lc_tare_params p;
	enum lc_tare_state state;
	double off_force_n, off_torque_nm;
	/* running tare: Welford */
	uint32_t n;
	double mf, m2f, mt, m2t;
	double last_std_force_n, last_std_torque_nm; /* of the last tare attempt */
};

void lc_tare_init(struct lc_tare *t, const struct lc_tare_params *p);
void lc_tare_request(struct lc_tare *t);

struct lc_tared {
	double force_n, torque_nm;
	bool over_range;
};
/* Feeds one untared sample; returns the tared values. */
void lc_tare_sample(struct lc_tare *t, double force_n, double torque_nm, struct lc_tared *out);

#endif
