/*
 * ctl_delay.c - time-stamped delay line (see ctl_delay.h).
 *
 * The ring keeps the newest samples, as many as it holds (its capacity
 * spans the longest delay it was sized for), in time order: a delay made
 * longer live finds the history it needs. Each step pushes one sample,
 * dropping the oldest when full, and finds the newest sample old enough by
 * bisection over the ring: O(log capacity) per step.
 */
#include <math.h>

#include "rtloop/ctl_delay.h"

size_t ctl_delay_capacity(double max_delay_s, double period_s)
{
	/* Samples younger than the delay: at most ceil(d / P) + 1 with jitter,
	 * plus the one old enough, plus slack for a late step. */
	double d = max_delay_s > 0 ? max_delay_s : 0;
	return (size_t)ceil(d / period_s) + 4;
}

size_t ctl_delay_bytes(size_t cap)
{
	return cap * (sizeof(int64_t) + sizeof(double));
}

void ctl_delay_init(struct ctl_delay *d, size_t cap, void *mem, double delay_s)
{
	d->cap = cap;
	d->t_ns = mem;
	d->v = (double *)(d->t_ns + cap);
	d->overruns = 0;
	ctl_delay_set(d, delay_s);
	d->head = 0;
	d->n = 0;
	d->have_fill = false;
	d->dropped = false;
	d->fill = 0;
	d->out = 0;
}

void ctl_delay_set(struct ctl_delay *d, double delay_s)
{
	d->delay_ns = delay_s > 0 ? (int64_t)llround(delay_s * 1e9) : 0;
}

void ctl_delay_fill(struct ctl_delay *d, double value)
{
	d->head = 0;
	d->n = 0;
	d->fill = value;
	d->have_fill = true;
	d->dropped = false;
	d->out = value;
}

double ctl_delay_step(struct ctl_delay *d, int64_t t_ns, double v)
{
	if (!d->have_fill) {
		d->fill = v;
		d->have_fill = true;
	}
	int64_t due = t_ns - d->delay_ns;
	if (d->n == d->cap) { /* full: the oldest goes, history is shorter */
		d->head = (d->head + 1) % d->cap;
		d->n--;
		d->dropped = true;
	}
	size_t tail = (d->head + d->n) % d->cap;
	d->t_ns[tail] = t_ns;
	d->v[tail] = v;
	d->n++;

	if (d->t_ns[d->head] > due) {
		/* nothing old enough: the fill value (the signal before the line
		 * started), unless history was dropped: then the oldest sample
		 * kept, a shorter delay (counted), never the ancient fill */
		if (d->dropped)
			d->overruns++;
		d->out = d->dropped ? d->v[d->head] : d->fill;
		return d->out;
	}
	/* the newest sample old enough: t[lo] <= due, and above hi none is */
	size_t lo = 0, hi = d->n - 1;
	while (lo < hi) {
		size_t mid = lo + (hi - lo + 1) / 2;
		if (d->t_ns[(d->head + mid) % d->cap] <= due)
			lo = mid;
		else
			hi = mid - 1;
	}
	d->out = d->v[(d->head + lo) % d->cap];
	return d->out;
}
