/*
 * tune_dd.h - D-decomposition of the (K, zc) plane for the loop
 * L = K (s + zc) G(s) with exact delays, each region tested.
 *
 * The characteristic equation 1 + K (s + zc) G(s) = 0 is linear in
 * (K, K zc), so its roots cross the imaginary axis only on
 *  - the complex-root boundary, s = j w (w > 0):
 *        K(w) = Im H / w,  K zc(w) = Re H,   H = -1/G(j w),
 *    traced here as the locus (K(w), zc(w) = Re H / K(w));
 *  - the real-root boundary, s = 0: K zc = -1/G(0), absent when G(0) = 0
 *    (the rig's G_p has a zero at s = 0, so the rig has none);
 *  - the infinite-root boundary: absent for a strictly proper s G(s).
 * These curves cut the plane into regions with a constant number of
 * right-half-plane closed-loop poles.
 *
 * Each region is found and tested row by row: on the line zc = const the
 * crossing gains are the critical gains of (s + zc) G (tune_margins.h),
 * which split the row into intervals; each interval is tested once by the
 * Nyquist count at an interior gain (K = 0, the open loop, when the
 * interval contains it). Intervals of neighbouring rows that overlap in K
 * and have the same count are joined into one region.
 *
 * Invariants
 *  - The verdict of every interval is a Nyquist count with the exact
 *    delays; a count that could not be resolved is marked marginal and
 *    never reported as stable.
 *  - Rows are evenly spaced from zc_min to zc_max inclusive; region
 *    shapes are resolved to that spacing, crossings along a row exactly.
 */
#ifndef RTRIG_RIGTUNE_TUNE_DD_H
#define RTRIG_RIGTUNE_TUNE_DD_H

#include <stdbool.h>
#include <stddef.h>

#include "tools/rigtune/tune_tf.h"

struct tune_dd_opts {
	double k_min, k_max;   /* K window, N s^2/rad */
	double zc_min, zc_max; /* zc window, 1/s */
	int rows;              /* >= 2 */
};

struct tune_dd_locus_pt {
	double w_rad_s, k, kzc, zc; /* all NAN: a break (the curve left the window) */
};

struct tune_dd_interval {
	int row;
	double zc, k_lo, k_hi, k_test;
	int z_rhp;
	bool marginal;
	int region;
};

struct tune_dd_region {
	int id;
	int z_rhp;
	bool marginal;
	double k_test, zc_test;          /* where it was tested */
	double k_lo, k_hi, zc_lo, zc_hi; /* bounding box */
	int nintervals;
};

struct tune_dd {
	struct tune_dd_locus_pt *locus;
	size_t nlocus;
	struct tune_dd_interval *iv;
	size_t niv;
	struct tune_dd_region *rg;
	size_t nrg;
	bool real_root_boundary;
	double real_root_kzc;
	int p_rhp;      /* open-loop poles in the right half plane */
	size_t nstable; /* stable intervals */
};

int tune_dd_compute(const struct tune_tf *g, const struct tune_dd_opts *o, struct tune_dd *dd,
		    char err[TUNE_ERR_MAX]);

void tune_dd_free(struct tune_dd *dd);

/* The region (index into rg) containing (k, zc) on the nearest row, or -1. */
int tune_dd_region_at(const struct tune_dd *dd, double k, double zc);

#endif
