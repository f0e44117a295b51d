/*
 * ctl_window.c - sliding-window min/max/mean with monotonic deques (see
 * ctl_window.h).
 */
#include <math.h>

#include "rtloop/ctl_window.h"

/* The rings have a power-of-two number of slots >= cap, so that indexing
 * is a mask, not a division (this runs several times per control step). */
static size_t ring_slots(size_t cap)
{
	size_t n = 1;
	while (n < cap)
		n <<= 1;
	return n;
}

size_t ctl_window_bytes(size_t cap)
{
	return ring_slots(cap) * (sizeof(int64_t) + sizeof(double) + 2 * sizeof(uint64_t));
}

void ctl_window_init(struct ctl_window *w, size_t cap, void *mem, double window_s)
{
	size_t slots = ring_slots(cap);
	w->cap = cap;
	w->mask = slots - 1;
	w->t_ns = mem;
	w->v = (double *)(w->t_ns + slots);
	w->dmin = (uint64_t *)(w->v + slots);
	w->dmax = w->dmin + slots;
	ctl_window_set(w, window_s);
	w->overruns = 0;
	ctl_window_reset(w);
}

void ctl_window_set(struct ctl_window *w, double window_s)
{
	w->window_ns = (int64_t)llround(window_s * 1e9);
}

void ctl_window_reset(struct ctl_window *w)
{
	w->lo = w->hi = 0;
	w->min_head = w->min_n = w->max_head = w->max_n = 0;
	w->sum = w->comp = 0;
	w->t_start_ns = 0;
}

static double val(const struct ctl_window *w, uint64_t seq)
{
	return w->v[seq & w->mask];
}

/* Neumaier's compensated addition: sum + comp is the exact sum to within
 * rounding of the compensation, whatever the magnitudes (a spike in the
 * window does not swallow the small values added beside it). */
static void sum_add(struct ctl_window *w, double x)
{
	double t = w->sum + x;
	if (fabs(w->sum) >= fabs(x))
		w->comp += (w->sum - t) + x;
	else
		w->comp += (x - t) + w->sum;
	w->sum = t;
}

static void drop_oldest(struct ctl_window *w)
{
	sum_add(w, -val(w, w->lo));
	if (w->min_n && w->dmin[w->min_head] == w->lo) {
		w->min_head = (w->min_head + 1) & w->mask;
		w->min_n--;
	}
	if (w->max_n && w->dmax[w->max_head] == w->lo) {
		w->max_head = (w->max_head + 1) & w->mask;
		w->max_n--;
	}
	w->lo++;
	if (w->lo == w->hi)
		w->sum = w->comp = 0; /* empty: exact */
}

void ctl_window_expire(struct ctl_window *w, int64_t now_ns)
{
	while (w->lo < w->hi && w->t_ns[w->lo & w->mask] <= now_ns - w->window_ns)
		drop_oldest(w);
}

void ctl_window_push(struct ctl_window *w, int64_t t_ns, double v)
{
	if (w->hi - w->lo == w->cap) {
		drop_oldest(w);
		w->overruns++;
	}
	if (w->lo == w->hi)
		w->t_start_ns = t_ns;
	uint64_t s = w->hi++;
	w->t_ns[s & w->mask] = t_ns;
	w->v[s & w->mask] = v;
	sum_add(w, v);

	/* min deque: values strictly increasing from front to back */
	while (w->min_n && val(w, w->dmin[(w->min_head + w->min_n - 1) & w->mask]) >= v)
		w->min_n--;
	w->dmin[(w->min_head + w->min_n) & w->mask] = s;
	w->min_n++;
	/* max deque: values strictly decreasing */
	while (w->max_n && val(w, w->dmax[(w->max_head + w->max_n - 1) & w->mask]) <= v)
		w->max_n--;
	w->dmax[(w->max_head + w->max_n) & w->mask] = s;
	w->max_n++;

	ctl_window_expire(w, t_ns);
}

void ctl_window_stats(const struct ctl_window *w, int64_t now_ns, struct ctl_window_stats *s)
{
	s->n = (size_t)(w->hi - w->lo);
	if (s->n == 0) {
		s->min = s->max = s->mean = 0;
		s->full = false;
		return;
	}
	s->min = val(w, w->dmin[w->min_head]);
	s->max = val(w, w->dmax[w->max_head]);
	s->mean = (w->sum + w->comp) / (double)s->n;
	s->full = now_ns - w->t_start_ns >= w->window_ns;
}
