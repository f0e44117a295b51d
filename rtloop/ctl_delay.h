/*
 * ctl_delay.h - a pure time delay on a scalar signal sampled once per
 * control step, in a preallocated ring of time-stamped samples.
 *
 * Output at time t: the newest sample whose time stamp is <= t - delay.
 * With samples every period P the output is therefore late by
 * delay + [0, P): accurate to within one control period, whatever the
 * delay, and still right when a step comes late (the stamps are real times,
 * not step counts). The line keeps as much history as its capacity holds,
 * so a delay changed live (up to what the capacity was sized for) is
 * exact from the next step: a longer one reads older samples, never the
 * fill value, once the line has run that long.
 *
 * Invariants
 *  - No allocation: the caller gives storage of ctl_delay_bytes(capacity)
 *    bytes; capacity comes from ctl_delay_capacity(max delay, period).
 *  - Before the line holds a sample old enough, the output is the fill
 *    value (ctl_delay_fill(), or else the first sample pushed): the signal
 *    is taken as constant before the line started.
 *  - A full ring drops its oldest sample. When the output would need a
 *    dropped one (steps faster than the period the line was sized for, or
 *    a delay longer than it holds), it is the oldest sample kept, and the
 *    step is counted in `overruns`: the delay is then short by at most the
 *    dropped time, never long.
 */
#ifndef RTRIG_RTLOOP_CTL_DELAY_H
#define RTRIG_RTLOOP_CTL_DELAY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct ctl_delay {
	int64_t delay_ns;
	size_t cap;       /* slots */
	size_t head;      /* index of the oldest sample */
	size_t n;         /* samples held */
	int64_t *t_ns;    /* [cap] time stamps */
	double *v;        /* [cap] values */
	double fill;      /* output until a sample is old enough */
	bool have_fill;
	bool dropped;     /* a sample dropped since the last fill (the ring was full) */
	double out;       /* last output */
	uint64_t overruns; /* steps whose output needed a dropped sample (delay short) */
};

/* Slots needed for delays up to max_delay_s with one push per period_s. */
size_t ctl_delay_capacity(double max_delay_s, double period_s);
/* Bytes of storage for `cap` slots (8-byte aligned). */
size_t ctl_delay_bytes(size_t cap);

/* mem: ctl_delay_bytes(cap) bytes, 8-byte aligned, owned by the caller. */
void ctl_delay_init(struct ctl_delay *d, size_t cap, void *mem, double delay_s);
/* Changes the delay (<= what the capacity was sized for); keeps history:
 * the next output is the signal delayed by the new delay. */
void ctl_delay_set(struct ctl_delay *d, double delay_s);
/* Forgets the history: the output is `value` until new samples are old enough. */
void ctl_delay_fill(struct ctl_delay *d, double value);
/* Pushes (t_ns, v) and returns the delayed value. t_ns must not decrease. */
double ctl_delay_step(struct ctl_delay *d, int64_t t_ns, double v);

#endif
