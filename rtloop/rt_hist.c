/*
 * rt_hist.c - fixed-bin duration histograms (see rt_hist.h for the
 * single-writer rule and why every access is relaxed).
 */
#include <math.h>

#include "rtloop/rt_hist.h"

void rt_hist_init(struct rt_hist *h, int64_t bin_ns)
{
	h->bin_ns = bin_ns > 0 ? bin_ns : 1;
	for (int i = 0; i < RT_HIST_BINS; i++)
		atomic_init(&h->bins[i], 0);
	atomic_init(&h->overflow, 0);
	atomic_init(&h->count, 0);
	atomic_init(&h->sum_ns, 0);
	atomic_init(&h->min_ns, INT64_MAX);
	atomic_init(&h->max_ns, 0);
}

void rt_hist_read(const struct rt_hist *h, struct rt_hist_snap *out)
{
	out->bin_ns = h->bin_ns;
	for (int i = 0; i < RT_HIST_BINS; i++)
		out->bins[i] = atomic_load_explicit(&h->bins[i], memory_order_relaxed);
	out->overflow = atomic_load_explicit(&h->overflow, memory_order_relaxed);
	out->count = atomic_load_explicit(&h->count, memory_order_relaxed);
	out->sum_ns = atomic_load_explicit(&h->sum_ns, memory_order_relaxed);
	out->min_ns = atomic_load_explicit(&h->min_ns, memory_order_relaxed);
	out->max_ns = atomic_load_explicit(&h->max_ns, memory_order_relaxed);
}

uint64_t rt_hist_total(const struct rt_hist_snap *s)
{
	uint64_t n = s->overflow;
	for (int i = 0; i < RT_HIST_BINS; i++)
		n += s->bins[i];
	return n;
}

int64_t rt_hist_quantile_ns(const struct rt_hist_snap *s, double q)
{
	uint64_t total = rt_hist_total(s);
	if (total == 0)
		return -1;
	if (q > 1)
		q = 1;
	/* the rank of the quantile: at least 1, at most total */
	double want = ceil(q * (double)total);
	uint64_t rank = want < 1 ? 1 : (uint64_t)want;
	uint64_t cum = 0;
	for (int i = 0; i < RT_HIST_BINS; i++) {
		cum += s->bins[i];
		if (cum >= rank)
			return (int64_t)i * s->bin_ns;
	}
	return s->max_ns;
}

double rt_hist_mean_ns(const struct rt_hist_snap *s)
{
	return s->count ? (double)s->sum_ns / (double)s->count : 0.0;
}

void rt_hist_merge(struct rt_hist_snap *a, const struct rt_hist_snap *b)
{
	for (int i = 0; i < RT_HIST_BINS; i++)
		a->bins[i] += b->bins[i];
	a->overflow += b->overflow;
	a->count += b->count;
	a->sum_ns += b->sum_ns;
	if (b->min_ns < a->min_ns)
		a->min_ns = b->min_ns;
	if (b->max_ns > a->max_ns)
		a->max_ns = b->max_ns;
}
