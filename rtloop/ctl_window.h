/*
 * ctl_window.h - min, max and mean of a signal over a sliding time window,
 * O(1) amortised per sample, in caller-provided storage.
 *
 * Samples are (t_ns, value), pushed with non-decreasing times. The window
 * holds the samples with t > now - window. Min and max come from monotonic
 * deques of sample sequence numbers (each sample enters and leaves each
 * deque once: O(1) amortised); the mean from a compensated (Neumaier)
 * running sum, O(1) per sample with no periodic rescan, so rounding cannot
 * accumulate and no cycle pays for a recount.
 *
 * Invariants
 *  - The deque fronts are the min and max of exactly the samples held.
 *  - No allocation: ctl_window_bytes(cap) bytes from the caller.
 *  - At most `cap` samples: a push into a full window drops the oldest
 *    (counted in `overruns`; size cap for window / shortest push interval).
 *  - "full" means the window has had samples for at least its whole length
 *    since it last became empty, so a statistic over a partial window is
 *    never reported as valid.
 */
#ifndef RTRIG_RTLOOP_CTL_WINDOW_H
#define RTRIG_RTLOOP_CTL_WINDOW_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct ctl_window {
	int64_t window_ns;
	size_t cap;        /* samples held at most */
	uint64_t mask;     /* ring slots - 1 (slots: a power of two >= cap) */
	int64_t *t_ns;     /* [mask + 1] ring of samples, slot = seq & mask */
	double *v;         /* [mask + 1] */
	uint64_t *dmin;    /* [mask + 1] ring deque of seqs, values increasing */
	uint64_t *dmax;    /* [mask + 1] ring deque of seqs, values decreasing */
	uint64_t lo, hi;   /* seqs held: [lo, hi) */
	size_t min_head, min_n, max_head, max_n;
	double sum, comp;  /* running sum and its compensation */
	int64_t t_start_ns; /* time of the first sample since the window was empty */
	uint64_t overruns;
};

struct ctl_window_stats {
	size_t n;
	double min, max, mean;
	bool full; /* samples span the whole window */
};

size_t ctl_window_bytes(size_t cap);
void ctl_window_init(struct ctl_window *w, size_t cap, void *mem, double window_s);
/* Changes the window length (samples beyond the new length leave at the next push). */
void ctl_window_set(struct ctl_window *w, double window_s);
void ctl_window_reset(struct ctl_window *w);
void ctl_window_push(struct ctl_window *w, int64_t t_ns, double v);
/* Drops samples older than the window at now_ns (without pushing). */
void ctl_window_expire(struct ctl_window *w, int64_t now_ns);
void ctl_window_stats(const struct ctl_window *w, int64_t now_ns, struct ctl_window_stats *s);

#endif
