/*
 * tune_margins.h - gain, phase and delay margins of a loop with exact
 * delays, and the real-axis crossings (critical gains) they rest on.
 *
 * Definitions (negative feedback, 1 + k L = 0; see tune_nyquist.h)
 *  - Critical gains: k = -1/L(j w) wherever L(j w) is real (w >= 0); the
 *    closed loop changes its number of right-half-plane poles only there.
 *  - Gain margin: the loop gain may rise by gm_up (the smallest critical
 *    gain above 1) and fall by gm_down (1 / the largest critical gain in
 *    (0, 1)) before a pole crosses the axis; gm = min(gm_up, gm_down). An
 *    open-loop-unstable loop has a finite gm_down (it needs a minimum gain);
 *    "gm >= 2" in rigtune means 6 dB both ways.
 *  - Phase margin at a gain crossover (|L| = 1): 180 deg + arg L, wrapped
 *    into (-180, 180]; pm_deg is the crossover's with the smallest |pm|.
 *  - Delay margin: the smallest extra delay that puts a crossover on -1,
 *    min over crossovers of (pm mod 360 deg)/w; meaningful (not NaN) only
 *    when the closed loop is stable.
 *
 * Invariants
 *  - Crossings are bracketed between consecutive samples of the adaptive
 *    contour (tune_path.h, at most 0.1 rad of phase and 0.1 in ln|L| apart,
 *    so no crossing falls between brackets unseen) and refined by Brent's
 *    method (GSL) on the exact response to 1e-12 relative in w.
 *  - Crossings where |L| < 1e-3 (critical gains above 1000) are not
 *    reported; the lists hold at most TUNE_MARGINS_MAX entries and say
 *    when more existed.
 */
#ifndef RTRIG_RIGTUNE_TUNE_MARGINS_H
#define RTRIG_RIGTUNE_TUNE_MARGINS_H

#include <stdbool.h>

#include "tools/rigtune/tune_nyquist.h"

#define TUNE_MARGINS_MAX 64

struct tune_real_crossing {
	double w_rad_s;
	double k; /* critical gain -1/L(j w): > 0 on the negative real axis */
};

struct tune_gain_crossing {
	double w_rad_s;
	double pm_deg;
	double dm_s;
};

struct tune_margins {
	struct tune_nyquist ny; /* the loop closed with gain 1 */
	bool stable;
	int n_real;
	struct tune_real_crossing real[TUNE_MARGINS_MAX];
	int n_gc;
	struct tune_gain_crossing gc[TUNE_MARGINS_MAX];
	bool truncated;
	double gm_up, w_gm_up_rad_s;     /* INFINITY: none */
	double gm_down, w_gm_down_rad_s; /* INFINITY: none */
	double gm, w_gm_rad_s;
	double pm_deg, w_pm_rad_s; /* NAN: no gain crossover */
	double dm_s, w_dm_rad_s;   /* NAN: none or unstable */
};

/* Real-axis crossings of the sampled response (both signs of L), refined;
 * only those with gain_max |L| above the significance level. Returns the
 * count (<= max; *truncated set when there were more), or -1 when the
 * refinement fails. */
int tune_real_crossings(const struct tune_tf *tf, const struct tune_path *path, double gain_max,
			struct tune_real_crossing *out, int max, bool *truncated);

/* Every margin of tf at gain 1. 0, or -1 with err. */
int tune_margins_compute(const struct tune_tf *tf, struct tune_margins *m, char err[TUNE_ERR_MAX]);

/* 20 log10(x), INFINITY for x = inf. */
double tune_db(double x);

#endif
