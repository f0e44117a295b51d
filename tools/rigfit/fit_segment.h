/*
 * fit_segment.h - steady plateaus found in a raw sweep recording.
 *
 * The recording is cut into consecutive blocks of block_s. A block is
 * steady when the standard deviation of the bit speed is at most speed_tol
 * of its mean magnitude (floor 10 RPM: fit_speed_rel_std(), the rule a
 * plateau table's plateaus are screened by too) and that of WOB at most wob_tol of
 * its mean (floor 5 N, so an off-bottom or stopped stretch counts as
 * steady here and is dropped later as off bottom or near zero speed).
 * Runs of steady blocks whose means stay within the same tolerances of the
 * run's first block form a candidate; its first and last blocks are
 * dropped as guards against the edges of the ramps around it, and what
 * remains must last at least min_s. Means and standard deviations are
 * then taken over the rows of the kept blocks.
 *
 * Every stretch of the recording ends up in the output, kept or not, in
 * time order, so the report can say what was dropped and why.
 *
 * Invariants: O(rows); times must increase strictly (refused otherwise,
 * naming the line); the output is malloc'ed and owned by the caller.
 */
#ifndef RTRIG_RIGFIT_FIT_SEGMENT_H
#define RTRIG_RIGFIT_FIT_SEGMENT_H

#include <stddef.h>

#include "tools/rigfit/fit_csv.h"
#include "tools/rigfit/fit_plateau.h"

struct fit_seg_opts {
	double block_s;   /* default 0.5 s */
	double speed_tol; /* relative std of the bit speed, default 0.02 */
	double wob_tol;   /* relative std of WOB, default 0.05 */
	double min_s;     /* shortest plateau kept, default 2 s */
};

#define FIT_SEG_DEFAULTS                                                                     \
	{ .block_s = 0.5, .speed_tol = FIT_SPEED_TOL, .wob_tol = 0.05, .min_s = 2.0 }

struct fit_seg_in {
	const double *t_s, *omega2_rad_s, *wob_n, *tob_nm;
	const int *line; /* source lines, for messages */
	size_t n;
	const char *path;
};

/* 0 with the stretches in *out (*nout of them; the kept ones still to be
 * screened by fit_plateaus_screen), or -1 with err (times not increasing,
 * too short, out of memory). */
int fit_segment(const struct fit_seg_in *in, const struct fit_seg_opts *o,
		struct fit_plateau **out, size_t *nout, char err[FIT_ERR_MAX]);

#endif
