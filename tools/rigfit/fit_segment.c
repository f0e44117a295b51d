/*
 * fit_segment.c - see fit_segment.h. Invariants kept here: blocks tile the
 * rows without gaps or overlaps; every block belongs to exactly one output
 * stretch; a run's guard blocks go to the unsteady stretches around it.
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/rigfit/fit_map.h"
#include "tools/rigfit/fit_segment.h"

/* Below these the tolerances apply to the floor instead of the mean (an
 * off-bottom or stopped stretch is judged on absolute scatter): 10 RPM is
 * the near-zero screening speed (the bit speed's floor is
 * fit_speed_rel_std()'s, the rule a plateau table is screened by), 5 N a
 * few sensor noise deviations. */
#define FLOOR_RAD_S (FIT_RPM_MIN * FIT_RAD_S_PER_RPM)
#define FLOOR_N 5.0

struct block {
	size_t i0, i1; /* rows [i0, i1) */
	double w_mean, w_rel, f_mean, f_rel; /* speed and WOB: mean, std / max(|mean|, floor) */
	bool steady;
};

struct out {
	struct fit_plateau *p;
	size_t n, cap;
};

static void stats(const double *x, size_t i0, size_t i1, double *mean, double *std)
{
	double m = 0, m2 = 0;
	size_t k = 0;
	for (size_t i = i0; i < i1; i++) { /* Welford */
		double d = x[i] - m;
		m += d / (double)++k;
		m2 += d * (x[i] - m);
	}
	*mean = k ? m : NAN;
	*std = k > 1 ? sqrt(m2 / (double)(k - 1)) : 0;
}

static struct fit_plateau *push(struct out *o, const struct fit_seg_in *in, size_t i0, size_t i1)
{
	if (o->n == o->cap) {
		size_t cap = o->cap ? 2 * o->cap : 64;
		struct fit_plateau *p = realloc(o->p, cap * sizeof *p);
		if (!p)
			return NULL;
		o->p = p;
		o->cap = cap;
	}
	struct fit_plateau *q = &o->p[o->n];
	memset(q, 0, sizeof *q);
	q->id = (int)o->n++;
	q->t_begin_s = in->t_s[i0];
	q->t_end_s = in->t_s[i1 - 1];
	stats(in->omega2_rad_s, i0, i1, &q->omega2_rad_s, &q->omega2_std_rad_s);
	stats(in->wob_n, i0, i1, &q->wob_n, &q->wob_std_n);
	stats(in->tob_nm, i0, i1, &q->tob_nm, &q->tob_std_nm);
	q->n = (double)(i1 - i0);
	q->complete = true;
	return q;
}

/* An unsteady stretch of blocks [b0, b1). */
static int push_unsteady(struct out *o, const struct fit_seg_in *in, const struct block *b,
			 size_t b0, size_t b1, const struct fit_seg_opts *opt)
{
	if (b0 >= b1)
		return 0;
	struct fit_plateau *q = push(o, in, b[b0].i0, b[b1 - 1].i1);
	if (!q)
		return -1;
	double w = 0, f = 0;
	bool any_unsteady = false;
	for (size_t k = b0; k < b1; k++) {
		w = fmax(w, b[k].w_rel);
		f = fmax(f, b[k].f_rel);
		any_unsteady |= !b[k].steady;
	}
	if (!any_unsteady)
		snprintf(q->why, sizeof q->why, "edge of a steady stretch (guard block%s)",
			 b1 - b0 > 1 ? "s" : "");
	else if (w > opt->speed_tol)
		fit_unsteady_why(q->why, sizeof q->why, w, opt->speed_tol, true);
	else
		snprintf(q->why, sizeof q->why, "unsteady: WOB std up to %.3g%% of its mean (> %.3g%%)",
			 100 * f, 100 * opt->wob_tol);
	return 0;
}

/* A run of steady blocks [b0, b1): guards, duration, output. */
static int close_run(struct out *o, const struct fit_seg_in *in, const struct block *b, size_t b0,
		     size_t b1, const struct fit_seg_opts *opt, size_t *pending)
{
	size_t m = b1 - b0;
	if (m < 3) /* nothing between the guards: the blocks stay pending */
		return 0;
	if (push_unsteady(o, in, b, *pending, b0 + 1, opt) < 0)
		return -1;
	size_t i0 = b[b0 + 1].i0, i1 = b[b1 - 2].i1;
	struct fit_plateau *q = push(o, in, i0, i1);
	if (!q)
		return -1;
	double len = in->t_s[i1 - 1] - in->t_s[i0];
	q->kept = len >= opt->min_s;
	if (!q->kept)
		snprintf(q->why, sizeof q->why, "steady for %.3g s only (< %g s after guards)", len,
			 opt->min_s);
	*pending = b1 - 1; /* the trailing guard starts the next unsteady stretch */
	return 0;
}

static bool within(double x, double ref, double tol, double floor)
{
	return fabs(x - ref) <= tol * fmax(fabs(ref), floor);
}

static int check_input(const struct fit_seg_in *in, const struct fit_seg_opts *o,
		       char err[FIT_ERR_MAX])
{
	if (in->n < 2) {
		snprintf(err, FIT_ERR_MAX, "%s: %zu data rows: too short to find plateaus", in->path,
			 in->n);
		return -1;
	}
	for (size_t i = 1; i < in->n; i++)
		if (!(in->t_s[i] > in->t_s[i - 1])) {
			snprintf(err, FIT_ERR_MAX, "%s:%d: column t_s: %.9g is not after the previous "
				 "row's %.9g", in->path, in->line ? in->line[i] : 0, in->t_s[i],
				 in->t_s[i - 1]);
			return -1;
		}
	double dt = (in->t_s[in->n - 1] - in->t_s[0]) / (double)(in->n - 1);
	if (o->block_s < 5 * dt) {
		snprintf(err, FIT_ERR_MAX, "block of %g s holds fewer than 5 rows (rows every %.3g s)",
			 o->block_s, dt);
		return -1;
	}
	return 0;
}

int fit_segment(const struct fit_seg_in *in, const struct fit_seg_opts *o,
		struct fit_plateau **out, size_t *nout, char err[FIT_ERR_MAX])
{
	*out = NULL;
	*nout = 0;
	if (check_input(in, o, err) < 0)
		return -1;
	/* tile the rows into blocks: row i is in block floor((t_i - t_0) / block_s);
	 * a gap in the times leaves blocks out, it does not make empty ones */
	size_t nb_max = (size_t)((in->t_s[in->n - 1] - in->t_s[0]) / o->block_s) + 1;
	if (nb_max > in->n)
		nb_max = in->n;
	struct block *b = calloc(nb_max, sizeof *b);
	struct out O = { 0 };
	if (!b)
		goto oom;
	size_t nb = 0;
	for (size_t i = 0; i < in->n;) {
		double k = floor((in->t_s[i] - in->t_s[0]) / o->block_s);
		size_t j = i + 1;
		while (j < in->n && floor((in->t_s[j] - in->t_s[0]) / o->block_s) == k)
			j++;
		struct block *q = &b[nb++];
		double ws, fs;
		q->i0 = i;
		q->i1 = j;
		stats(in->omega2_rad_s, i, j, &q->w_mean, &ws);
		stats(in->wob_n, i, j, &q->f_mean, &fs);
		q->w_rel = fit_speed_rel_std(q->w_mean, ws);
		q->f_rel = fs / fmax(fabs(q->f_mean), FLOOR_N);
		q->steady = j - i >= 3 && q->w_rel <= o->speed_tol && q->f_rel <= o->wob_tol;
		i = j;
	}
	size_t pending = 0, run0 = 0;
	bool in_run = false;
	for (size_t k = 0; k <= nb; k++) {
		bool joins = k < nb && b[k].steady && in_run &&
			     within(b[k].w_mean, b[run0].w_mean, o->speed_tol, FLOOR_RAD_S) &&
			     within(b[k].f_mean, b[run0].f_mean, o->wob_tol, FLOOR_N);
		if (joins)
			continue;
		if (in_run && close_run(&O, in, b, run0, k, o, &pending) < 0)
			goto oom;
		in_run = k < nb && b[k].steady;
		run0 = k;
	}
	if (push_unsteady(&O, in, b, pending, nb, o) < 0)
		goto oom;
	free(b);
	*out = O.p;
	*nout = O.n;
	return 0;
oom:
	free(b);
	free(O.p);
	snprintf(err, FIT_ERR_MAX, "out of memory");
	return -1;
}
