/*
 * ctl_quant.h - uniform quantisation of a telemetry value to N bits over a
 * configured range [min, max] (the paper: two 8-bit numbers per sample).
 *
 * Step q = (max - min) / (2^N - 1). The levels are the integer multiples of
 * q inside [min, max] (mid-tread), so zero is exact whenever the range
 * contains it and there are at most 2^N levels. A value is rounded to the
 * nearest level (halves away from zero); a value more than q/2 beyond the
 * outermost level is clipped to that level and the clip is reported (the
 * outermost levels lie within one step inside min and max).
 *
 * Invariants: pure; |out - in| <= q/2 unless clipped; out is monotonic in
 * in; a non-finite input gives the level nearest zero and counts as clipped.
 */
#ifndef RTRIG_RTLOOP_CTL_QUANT_H
#define RTRIG_RTLOOP_CTL_QUANT_H

#include <stdbool.h>

struct ctl_quant {
	bool on;
	double q;              /* step, in the signal's unit */
	long code_min, code_max; /* levels are code * q */
};

/* on = false: identity. Requires min < max and 1 <= bits <= 24 when on. */
void ctl_quant_init(struct ctl_quant *qz, bool on, int bits, double min, double max);

/* Quantised value; *clipped set when the input was outside the levels'
 * range (left untouched otherwise). */
double ctl_quant_apply(const struct ctl_quant *qz, double x, bool *clipped);

#endif
