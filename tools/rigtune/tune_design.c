/*
 * tune_design.c - grid search and Nelder-Mead refinement of the
 * recommended design (tune_design.h).
 *
 * Invariants
 *  - The grid is evaluated on closed-loop poles only (cheap); margins are
 *    computed for grid points in decreasing order of decay rate until
 *    `seeds` feasible seeds are found, so the expensive test runs only
 *    where it can matter.
 *  - The local search minimises f = -decay for feasible points and
 *    f = PENALTY + (gm_min - gm) otherwise, so it is pushed back into the
 *    feasible set; it never returns an infeasible point because the answer
 *    is the best feasible evaluation, tracked outside the simplex.
 *  - All GSL objects are freed on every path; GSL's abort handler is off
 *    while they run.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multimin.h>

#include "tools/rigtune/tune_clpoles.h"
#include "tools/rigtune/tune_design.h"
#include "tools/rigtune/tune_rig.h"
#include "tools/rigtune/tune_sampled.h"

#define PENALTY 1e3
#define NM_ITER 80

struct cand {
	double k, zc, decay;
};

struct search {
	const struct tune_tf *g;
	const struct tune_design_opts *o;
	struct tune_design *d;
	bool failed;
	char *err;
};

/* Decay rate from the poles alone; -INFINITY when unstable or uncertain. */
static int poles_decay(const struct tune_tf *g, const struct tune_design_opts *o, double k,
		       double zc, double *decay, char err[TUNE_ERR_MAX])
{
	struct tune_tf l;
	struct tune_clpoles cl;
	if (tune_kc_apply(g, k, zc, &l) < 0) {
		snprintf(err, TUNE_ERR_MAX, "loop degree overflow");
		return -1;
	}
	if (tune_clpoles_compute(&l, 1.0, &cl, err) < 0)
		return -1;
	*decay = (cl.uncertain || !(cl.abscissa_s < 0.0)) ? -INFINITY : -cl.abscissa_s;
	if (o->sampled && isfinite(*decay)) {
		struct tune_sampled sd;
		if (tune_sampled_analyse(o->sampled, k, zc, &sd, err) < 0)
			return -1;
		if (sd.applies)
			*decay = sd.stable ? fmin(*decay, sd.decay_per_s) : -INFINITY;
	}
	return 0;
}

int tune_design_eval(const struct tune_tf *g, const struct tune_design_opts *o, double k, double zc,
		     double *decay_per_s, struct tune_margins *margins, char err[TUNE_ERR_MAX])
{
	const double gm_min = o->gm_min;
	if (poles_decay(g, o, k, zc, decay_per_s, err) < 0)
		return -1;
	if (!margins)
		return isfinite(*decay_per_s);
	struct tune_tf l;
	if (tune_kc_apply(g, k, zc, &l) < 0 || tune_margins_compute(&l, margins, err) < 0)
		return -1;
	return isfinite(*decay_per_s) && margins->stable && margins->gm >= gm_min;
}

static void consider(struct tune_design *d, double k, double zc, double decay,
		     const struct tune_margins *m)
{
	if (d->found && decay <= d->decay_per_s)
		return;
	d->found = true;
	d->k_n_s2_per_rad = k;
	d->zc_per_s = zc;
	d->decay_per_s = decay;
	d->m = *m;
}

static double objective(const gsl_vector *x, void *arg)
{
	struct search *S = arg;
	const double k = gsl_vector_get(x, 0), zc = gsl_vector_get(x, 1);
	if (S->failed)
		return PENALTY * 10.0;
	if (k < S->o->k_min || k > S->o->k_max || zc < S->o->zc_min || zc > S->o->zc_max)
		return PENALTY * 2.0; /* outside the window */
	double decay;
	struct tune_margins m;
	S->d->evaluations++;
	const int f = tune_design_eval(S->g, S->o, k, zc, &decay, &m, S->err);
	if (f < 0) {
		S->failed = true;
		return PENALTY * 10.0;
	}
	if (f) {
		consider(S->d, k, zc, decay, &m);
		return -decay;
	}
	const double gm = isfinite(m.gm) ? m.gm : 0.0;
	return PENALTY + (m.stable ? fmax(0.0, S->o->gm_min - gm) : S->o->gm_min);
}

static int refine(struct search *S, double k0, double zc0, double dk, double dzc)
{
	gsl_multimin_function fn = { .f = objective, .n = 2, .params = S };
	gsl_vector *x = gsl_vector_alloc(2), *step = gsl_vector_alloc(2);
	gsl_multimin_fminimizer *m =
		gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, 2);
	int rc = -1;
	if (!x || !step || !m)
		goto out;
	gsl_vector_set(x, 0, k0);
	gsl_vector_set(x, 1, zc0);
	gsl_vector_set(step, 0, dk);
	gsl_vector_set(step, 1, dzc);
	if (gsl_multimin_fminimizer_set(m, &fn, x, step) != GSL_SUCCESS)
		goto out;
	for (int it = 0; it < NM_ITER && !S->failed; it++) {
		if (gsl_multimin_fminimizer_iterate(m) != GSL_SUCCESS)
			break;
		if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(m), 1e-4 * fmin(dk, dzc)) ==
		    GSL_SUCCESS)
			break;
	}
	rc = S->failed ? -1 : 0;
out:
	if (m)
		gsl_multimin_fminimizer_free(m);
	if (x)
		gsl_vector_free(x);
	if (step)
		gsl_vector_free(step);
	if (rc < 0 && !S->failed)
		snprintf(S->err, TUNE_ERR_MAX, "the local design search could not start");
	return rc;
}

static int cmp_cand(const void *a, const void *b)
{
	const struct cand *x = a, *y = b;
	if (x->decay != y->decay)
		return x->decay > y->decay ? -1 : 1;
	if (x->k != y->k)
		return x->k < y->k ? -1 : 1;
	return (x->zc > y->zc) - (x->zc < y->zc);
}

static int run(struct search *S, struct cand *c)
{
	const struct tune_design_opts *o = S->o;
	struct tune_design *d = S->d;
	const double dk = (o->k_max - o->k_min) / (o->grid_k - 1);
	const double dzc = (o->zc_max - o->zc_min) / (o->grid_zc - 1);
	int nc = 0;
	for (int i = 0; i < o->grid_k; i++)
		for (int j = 0; j < o->grid_zc; j++) {
			const double k = o->k_min + dk * i, zc = o->zc_min + dzc * j;
			double decay;
			d->n_grid++;
			if (k == 0.0 || poles_decay(S->g, o, k, zc, &decay, S->err) < 0) {
				if (k == 0.0)
					continue; /* the open loop is not a design */
				return -1;
			}
			if (isfinite(decay))
				c[nc++] = (struct cand){ k, zc, decay };
		}
	d->n_stable = nc;
	qsort(c, (size_t)nc, sizeof c[0], cmp_cand);
	int seeds = 0;
	double sk[64], sz[64];
	for (int i = 0; i < nc && seeds < o->seeds && seeds < 64; i++) {
		/* one local search per basin: skip the neighbours of a seed */
		bool near = false;
		for (int j = 0; j < seeds; j++)
			near |= fabs(c[i].k - sk[j]) <= 2.5 * dk &&
				fabs(c[i].zc - sz[j]) <= 2.5 * dzc;
		if (near)
			continue;
		double decay;
		struct tune_margins m;
		d->evaluations++;
		const int f = tune_design_eval(S->g, o, c[i].k, c[i].zc, &decay, &m, S->err);
		if (f < 0)
			return -1;
		if (m.stable && decay > d->best_decay_per_s) {
			d->any_stable = true;
			d->best_k_n_s2_per_rad = c[i].k;
			d->best_zc_per_s = c[i].zc;
			d->best_decay_per_s = decay;
			d->best_gm = m.gm;
		}
		if (!f)
			continue;
		d->n_feasible_grid++;
		consider(d, c[i].k, c[i].zc, decay, &m);
		if (refine(S, c[i].k, c[i].zc, 0.5 * dk, 0.5 * dzc) < 0)
			return -1;
		sk[seeds] = c[i].k;
		sz[seeds] = c[i].zc;
		seeds++;
	}
	return 0;
}

int tune_design_run(const struct tune_tf *g, const struct tune_design_opts *o,
		    struct tune_design *d, char err[TUNE_ERR_MAX])
{
	*d = (struct tune_design){ .best_decay_per_s = -INFINITY, .decay_per_s = -INFINITY };
	if (!(o->k_min < o->k_max) || !(o->zc_min < o->zc_max) || o->grid_k < 2 || o->grid_zc < 2 ||
	    !(o->gm_min >= 1.0) || o->seeds < 1) {
		snprintf(err, TUNE_ERR_MAX,
			 "design search: need a non-empty window, grids of at "
			 "least 2 points, gm_min >= 1 and a seed");
		return -1;
	}
	struct cand *c = malloc((size_t)o->grid_k * (size_t)o->grid_zc * sizeof *c);
	if (!c) {
		snprintf(err, TUNE_ERR_MAX, "out of memory for the design grid");
		return -1;
	}
	struct search S = { .g = g, .o = o, .d = d, .err = err };
	gsl_error_handler_t *old = gsl_set_error_handler_off();
	const int rc = run(&S, c);
	gsl_set_error_handler(old);
	free(c);
	return rc;
}
