/*
 * tune_design.h - the recommended controller: the (K, zc) that maximises
 * the closed-loop decay rate (minus the largest real part of the exact
 * closed-loop poles) subject to a gain margin of at least gm_min both ways
 * (tune_margins.h), for the loop L = K (s + zc) G(s).
 *
 * Method: a grid over the window ranks every stable design by decay rate;
 * the best grid designs that meet the margin seed a Nelder-Mead search
 * (GSL nmsimplex2) on the decay rate with the constraint as a penalty;
 * the best feasible point any evaluation saw is the answer.
 *
 * Decay rate: of the exact-delay continuous loop; with opts.sampled, the
 * smaller of that and the sampled-data loop's (the continuous ZOH model
 * neglects the sampler's aliases, which can cost decay rate), so the
 * recommendation is judged by the more pessimistic model.
 *
 * Invariants
 *  - A design is feasible only when the closed-loop poles (Padé of adequate
 *    order, polished on the exact delays) and the Nyquist count agree that
 *    it is stable, the rightmost pole is exact, and gm >= gm_min.
 *  - found = false says plainly that no design in the window meets the
 *    requirement; any_stable then says whether a stabilising design exists
 *    at all (and best_* describe the best one, whatever its margin).
 *  - Deterministic: the same inputs give the same design.
 */
#ifndef RTRIG_RIGTUNE_TUNE_DESIGN_H
#define RTRIG_RIGTUNE_TUNE_DESIGN_H

#include <stdbool.h>

#include "tools/rigtune/tune_margins.h"
#include "tools/rigtune/tune_rig.h"

struct tune_design_opts {
	double k_min, k_max;   /* N s^2/rad */
	double zc_min, zc_max; /* 1/s */
	int grid_k, grid_zc;   /* grid points per axis (>= 2) */
	double gm_min;         /* required gain margin factor (2 = 6 dB) */
	int seeds;             /* local searches (>= 1) */
	/* When not NULL and its hold is on, the sampled-data model of this rig
	 * (tune_sampled.h) must be stable too, and the decay rate is the
	 * smaller of the two models'. */
	const struct tune_rig *sampled;
};

struct tune_design {
	bool any_stable;
	bool found;
	double k_n_s2_per_rad, zc_per_s; /* the recommendation (when found) */
	double decay_per_s;
	struct tune_margins m;
	int n_grid, n_stable, n_feasible_grid, evaluations;
	/* the best stabilising grid design, margin regardless */
	double best_k_n_s2_per_rad, best_zc_per_s, best_decay_per_s, best_gm;
};

/* Default window and grid are chosen by the caller (tune_rig_window). */
int tune_design_run(const struct tune_tf *g, const struct tune_design_opts *o,
		    struct tune_design *d, char err[TUNE_ERR_MAX]);

/* Evaluates one design: decay rate (-abscissa; -INFINITY when it cannot be
 * trusted) and, when margins is not NULL, its margins. Returns 1 when
 * feasible, 0 when not, -1 on error. */
int tune_design_eval(const struct tune_tf *g, const struct tune_design_opts *o, double k, double zc,
		     double *decay_per_s, struct tune_margins *margins, char err[TUNE_ERR_MAX]);

#endif
