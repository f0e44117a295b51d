/*
 * ctl_sss.h - stick-slip severity over a sliding window (default 5 s):
 *
 *   SSS     = (omega2,max - omega2,min) / (2 |omega2,mean|)
 *   SSS_TOB = (TOB,max - TOB,min) / (2 |TOB,mean|)
 *
 * ~1 when the bit just stops, above 1 when it stops for a while or reverses,
 * 0 for steady drilling. omega2 is the down-hole sensor's own value (not the
 * emulated telemetry), one entry per new sensor sample; TOB one entry per
 * control step while the load cell is fresh.
 *
 * Invariants
 *  - A value is valid only over a full window with a mean magnitude of at
 *    least CTL_SSS_MIN_OMEGA_RAD_S / CTL_SSS_MIN_TOB_NM; otherwise it is
 *    reported as 0 with valid = false (never a division by ~0).
 *  - O(1) amortised per sample, storage given by the caller (ctl_window).
 */
#ifndef RTRIG_RTLOOP_CTL_SSS_H
#define RTRIG_RTLOOP_CTL_SSS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rtloop/ctl_window.h"

#define CTL_SSS_MIN_OMEGA_RAD_S 0.01
#define CTL_SSS_MIN_TOB_NM 1e-4

struct ctl_sss {
	struct ctl_window omega2, tob;
};

struct ctl_sss_out {
	double sss;       /* from omega2 */
	double sss_tob;   /* from TOB */
	bool valid, valid_tob;
	struct ctl_window_stats omega2_stats, tob_stats;
};

/* Window capacity for window_s with at most one sample per period_s. */
size_t ctl_sss_capacity(double window_s, double period_s);
size_t ctl_sss_bytes(size_t cap);
void ctl_sss_init(struct ctl_sss *s, size_t cap, void *mem, double window_s);
void ctl_sss_set_window(struct ctl_sss *s, double window_s);

void ctl_sss_push_omega2(struct ctl_sss *s, int64_t t_ns, double omega2_rad_s);
void ctl_sss_push_tob(struct ctl_sss *s, int64_t t_ns, double tob_nm);
/* Expires old samples and computes both severities at now_ns. */
void ctl_sss_eval(struct ctl_sss *s, int64_t now_ns, struct ctl_sss_out *out);

/* (max - min) / (2 |mean|), or 0 with *valid = false. */
double ctl_sss_of(const struct ctl_window_stats *st, double min_mean, bool *valid);

#endif
