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
 *   unsteady       the bit speed's std over the plateau above speed_tol of
 *                  its mean (fit_speed_rel_std(): the rule the recording's
 *                  plateau finder applies to each block): the bit
 *                  stick-slipped, its mean TOB is not the law's at the mean
 *                  speed; marked `unsteady`. A plateau without a speed std
 *                  (a table without omega2_std_rad_s) cannot be judged: it
 *                  is kept and marked `unjudged`. speed_tol 0 leaves the
 *                  rule out (stretches of a recording, judged block by
 *                  block when they were found)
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
	bool unsteady; /* dropped by the steadiness rule */
	bool unjudged; /* kept without a speed std to judge its steadiness by */
	char why[160]; /* why it was dropped (empty when kept) */
};

struct fit_screen_opts {
	double wob_min_n; /* off bottom at or below (default 1 N) */
	double rpm_min;   /* near zero speed below (default 10 RPM) */
	double speed_tol; /* unsteady above this fit_speed_rel_std() (default
			   * 0.02, --recording's block limit); 0: not judged */
};

#define FIT_WOB_MIN_N 1.0
#define FIT_RPM_MIN 10.0
#define FIT_SPEED_TOL 0.02

/* The bit speed's scatter as steadiness is judged, for a plateau and for a
 * block of a recording alike: std / max(|mean|, 10 RPM), the floor (the
 * near-zero speed) so that a stopped stretch is judged on absolute
 * scatter. Speeds in rad/s. */
double fit_speed_rel_std(double mean_rad_s, double std_rad_s);
/* The steadiness rule's reason, "unsteady: bit speed std 75.1% of its mean
 * (> 2%)", for a scatter rel (fit_speed_rel_std()) above tol; `up to`
 * prefixes the figure when it is the largest of several blocks. */
void fit_unsteady_why(char *out, size_t n, double rel, double tol, bool up_to);

/* Plateaus from a table read with the plateau columns (fit_col order:
 * wob, omega2, tob, then optional plateau, complete, tob_std, n_load,
 * omega2_std, wob_std, n_omega2: NULL columns are taken as unknown; a speed
 * std over fewer than 2 samples is unknown, whatever the column says). *out is
 * malloc'ed. 0 or -1 (out of memory). */
struct fit_plateau_cols {
	const double *wob, *omega2, *tob, *plateau, *complete, *tob_std, *n_load, *omega2_std,
		*wob_std, *n_omega2;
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
