/*
 * fit_plateau.h - steady plateaus (WOB, bit speed, TOB) for the law fit:
 * read from a sweep's plateau table (rigsim --plateaus, rtctl sweep),
 * screened, and turned into fit points with weights.
 *
 * Screening drops, in this order and with the reason recorded:
 *   incomplete     the sweep left it before its full recording time
 *   off bottom     mean WOB <= wob_min_n (no rock contact: the law gives 0)
 *   near zero      |bit speed| < rpm_min (the stick region, where the
 *                  smoothing dominates and the bit is rarely steady)
 *   wrong sign     TOB not of the sign of the speed (the law is odd)
 * A plateau found in a recording (fit_segment.h) arrives already marked
 * kept or dropped (unsteady, too short) and goes through the same rules.
 *
 * Weights: sigma_i = tob_std_i / sqrt(n_i), the standard error of the
 * plateau's mean TOB, floored at a tenth of the median sigma (so one
 * quantised, noise-free plateau cannot take all the weight); unweighted
 * when any kept plateau lacks a positive std or count.
 *
 * Invariants: SI in every field; speeds become RPM only in the fit points.
 */
#ifndef RTRIG_RIGFIT_FIT_PLATEAU_H
#define RTRIG_RIGFIT_FIT_PLATEAU_H

#include <stdbool.h>
#include <stddef.h>

#include "tools/rigfit/fit_csv.h"
#include "tools/rigfit/fit_law.h"

struct fit_plateau {
	int id;        /* plateau number (table) or index (recording) */
	int line;      /* source line in the table, 0 for a recording */
	double t_begin_s, t_end_s;
	double omega2_rad_s, omega2_std_rad_s;
	double wob_n, wob_std_n;
	double tob_nm, tob_std_nm;
	double n;      /* samples behind the TOB mean (0 unknown) */
	bool complete;
	bool kept;
	char why[160]; /* why it was dropped (empty when kept) */
};

struct fit_screen_opts {
	double wob_min_n; /* off bottom at or below (default 1 N) */
	double rpm_min;   /* near zero speed below (default 10 RPM) */
};

#define FIT_WOB_MIN_N 1.0
#define FIT_RPM_MIN 10.0

/* Plateaus from a table read with the plateau columns (fit_col order:
 * wob, omega2, tob, then optional plateau, complete, tob_std, n_load,
 * omega2_std, wob_std: NULL columns are taken as unknown). *out is
 * malloc'ed. 0 or -1 (out of memory). */
struct fit_plateau_cols {
	const double *wob, *omega2, *tob, *plateau, *complete, *tob_std, *n_load, *omega2_std,
		*wob_std;
};
int fit_plateaus_from_table(const struct fit_plateau_cols *c, const int *line, size_t n,
			    struct fit_plateau **out);

/* Applies the screening rules to the plateaus still kept. Returns how many
 * remain kept. */
size_t fit_plateaus_screen(struct fit_plateau *p, size_t n, const struct fit_screen_opts *o);

/* Fit points of the kept plateaus (pt has room for n), in order; *weighted
 * says whether every point got a sigma, *why (static) says why not. */
size_t fit_plateaus_points(const struct fit_plateau *p, size_t n, struct fit_law_point *pt,
			   bool *weighted, const char **why);

#endif
