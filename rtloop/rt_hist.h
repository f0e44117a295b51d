/*
 * rt_hist.h - fixed-bin histograms of durations (wake-up latency, compute
 * time) written by one real-time thread and read by any other thread.
 *
 * A histogram has RT_HIST_BINS bins of bin_ns each (bin b counts values in
 * [b * bin_ns, (b + 1) * bin_ns)), an overflow count for values beyond the
 * last bin, and the count, sum, min and max of every value added.
 *
 * Invariants
 *  - One writer: rt_hist_add() is called from one thread only; it is a few
 *    relaxed loads and stores (no read-modify-write, no system call, no
 *    allocation, bounded time).
 *  - Readers copy the histogram with rt_hist_read(). Every field is an
 *    atomic word, so the copy is data-race free; fields are not a
 *    consistent cut (the writer may add values during the copy), so every
 *    statistic of a copy (total, quantiles) is computed from its bins and
 *    overflow only: a quantile never refers to a value the copy lacks.
 *  - No barrier is needed (no field publishes another): all accesses are
 *    relaxed.
 */
#ifndef RTRIG_RTLOOP_RT_HIST_H
#define RTRIG_RTLOOP_RT_HIST_H

#include <stdatomic.h>
#include <stdint.h>

#define RT_HIST_BINS 10000 /* 1 us bins: 0..10 ms (VMs and loaded hosts reach ms) */

struct rt_hist {
	int64_t bin_ns; /* set at init, read-only afterwards */
	_Atomic uint64_t bins[RT_HIST_BINS];
	_Atomic uint64_t overflow;
	_Atomic uint64_t count;
	_Atomic int64_t sum_ns;
	_Atomic int64_t min_ns;
	_Atomic int64_t max_ns;
};

/* A reader's copy. */
struct rt_hist_snap {
	int64_t bin_ns;
	uint64_t bins[RT_HIST_BINS];
	uint64_t overflow;
	uint64_t count;  /* as read; use rt_hist_total() for statistics */
	int64_t sum_ns;
	int64_t min_ns;  /* INT64_MAX when empty */
	int64_t max_ns;  /* 0 when empty */
};

void rt_hist_init(struct rt_hist *h, int64_t bin_ns);

/* Adds one value (negative values count as 0). Single writer. */
static inline void rt_hist_add(struct rt_hist *h, int64_t v_ns)
{
	if (v_ns < 0)
		v_ns = 0;
	int64_t b = v_ns / h->bin_ns;
	_Atomic uint64_t *slot = b < RT_HIST_BINS ? &h->bins[b] : &h->overflow;
	/* relaxed load + store, not fetch_add: one writer, no lock prefix */
	atomic_store_explicit(slot, atomic_load_explicit(slot, memory_order_relaxed) + 1,
			      memory_order_relaxed);
	atomic_store_explicit(&h->count,
			      atomic_load_explicit(&h->count, memory_order_relaxed) + 1,
			      memory_order_relaxed);
	atomic_store_explicit(&h->sum_ns,
			      atomic_load_explicit(&h->sum_ns, memory_order_relaxed) + v_ns,
			      memory_order_relaxed);
	if (v_ns < atomic_load_explicit(&h->min_ns, memory_order_relaxed))
		atomic_store_explicit(&h->min_ns, v_ns, memory_order_relaxed);
	if (v_ns > atomic_load_explicit(&h->max_ns, memory_order_relaxed))
		atomic_store_explicit(&h->max_ns, v_ns, memory_order_relaxed);
}

/* Copies h (any thread). */
void rt_hist_read(const struct rt_hist *h, struct rt_hist_snap *out);

/* Values in the copy: sum of the bins and the overflow. */
uint64_t rt_hist_total(const struct rt_hist_snap *s);

/*
 * The q-quantile (0 < q <= 1) as the lower edge of the first bin at which
 * the cumulative count reaches q * total (the convention of cyclictest's
 * histogram); the copy's max_ns when that happens only in the overflow;
 * -1 when the copy is empty.
 */
int64_t rt_hist_quantile_ns(const struct rt_hist_snap *s, double q);

/* Mean of the values added (sum / count as read), ns; 0 when empty. */
double rt_hist_mean_ns(const struct rt_hist_snap *s);

/* Adds b's bins into a (same bin width); for pooling runs. */
void rt_hist_merge(struct rt_hist_snap *a, const struct rt_hist_snap *b);

#endif
