/*
 * ctl_telemetry.h - the paper's field telemetry emulated on the bench:
 *
 *   down-hole path:  sensor sample -> hold T -> quantise N bits -> delay t_d
 *   axial path:      WOB reference (N)                     -> delay t_a
 *
 * Each stage can be off ([telemetry] keys). The order of the down-hole path
 * follows the field: the tool samples, encodes and transmits; the surface
 * sees the value t_d later and holds it until the next one arrives.
 *
 * Invariants
 *  - No allocation after ctl_telemetry_init(): the three delay lines live
 *    in caller-provided storage of ctl_telemetry_bytes() bytes, sized for
 *    max(max_delay_s, t_d, t_a) at the control period.
 *  - The held, quantised and delayed values are all reported, so a recorder
 *    can show what the law saw and why.
 */
#ifndef RTRIG_RTLOOP_CTL_TELEMETRY_H
#define RTRIG_RTLOOP_CTL_TELEMETRY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rtloop/ctl_delay.h"
#include "rtloop/ctl_params.h"
#include "rtloop/ctl_quant.h"
#include "rtloop/ctl_zoh.h"

struct ctl_telemetry {
	struct ctl_zoh zoh;
	struct ctl_quant q_omega2, q_domega2;
	struct ctl_delay d_omega2, d_domega2, d_axial;
	struct ctl_delay d_valid; /* the held sample's `valid`, as 0/1, beside the values */
	size_t cap;          /* slots of each delay line */
	double cap_delay_s;  /* longest delay the lines can hold */
};

/* What the down-hole path delivers this step. */
struct ctl_dh_out {
	double omega2_rad_s;   /* held, quantised, delayed: what the law uses */
	double domega2_rad_s2;
	struct ctl_dh_sample held; /* held sample (before quantisation and delay) */
	bool latched;          /* the hold took a new sample this step */
	bool valid;            /* the delayed values come from a sample taken while the
				* channel was fresh (exact: the same hold and delay) */
	bool clipped;          /* a quantiser clipped this step */
};

/* Storage for the delay lines of parameters p. */
size_t ctl_telemetry_bytes(const struct ctl_params *p);

/* mem: ctl_telemetry_bytes(p) bytes, 8-byte aligned. */
void ctl_telemetry_init(struct ctl_telemetry *tm, const struct ctl_params *p, void *mem);

/* Applies new telemetry parameters without touching memory. Returns false
 * (and changes nothing) when a delay exceeds the lines' capacity. */
bool ctl_telemetry_configure(struct ctl_telemetry *tm, const struct ctl_params *p);

/* One step of the down-hole path with the latest sensor sample. */
void ctl_telemetry_downhole(struct ctl_telemetry *tm, int64_t t_ns, const struct ctl_dh_sample *in,
			    struct ctl_dh_out *out);

/* One step of the axial path: returns the WOB reference delayed by t_a. */
double ctl_telemetry_axial(struct ctl_telemetry *tm, int64_t t_ns, double ref_n);
/* Restarts the axial path at a constant value (entering WOB control). */
void ctl_telemetry_axial_fill(struct ctl_telemetry *tm, double ref_n);

/* Samples dropped by the delay lines so far (0 in a healthy run). */
uint64_t ctl_telemetry_overruns(const struct ctl_telemetry *tm);

#endif
