/*
 * tune_envelope.h - the stick-slip envelope: the linearised torsional mode
 * over a grid of operating points (WOB x RPM), stable or not and its
 * growth rate; optionally with a feedback design in the loop (closed-loop
 * rightmost pole instead of the open-loop one).
 *
 * Invariants
 *  - Grid points are evenly spaced, endpoints included; cell (i, j) is
 *    WOB i, RPM j, stored row-major by WOB.
 *  - The boundary is the RPM where the open-loop growth rate changes sign
 *    on each WOB row (bisection to 1e-6 RPM), NAN where the row has none.
 *  - Closed-loop points use the same loop model as every other verb
 *    (tune_rig.h) at each operating point.
 */
#ifndef RTRIG_RIGTUNE_TUNE_ENVELOPE_H
#define RTRIG_RIGTUNE_TUNE_ENVELOPE_H

#include <stdbool.h>

#include "tools/rigtune/tune_rig.h"

struct tune_envelope_opts {
	double wob_min_n, wob_max_n;
	int wob_steps;
	double rpm_min, rpm_max;
	int rpm_steps;
	bool closed; /* include the design below */
	double k_n_s2_per_rad, zc_per_s;
};

struct tune_envelope_pt {
	double wob_n, rpm;
	double sigma_s; /* open-loop growth rate (> 0 unstable) */
	double zeta;
	double cl_sigma_s; /* closed-loop abscissa (closed only, else NAN) */
	bool stable;       /* of the loop analysed (closed when closed) */
};

struct tune_envelope {
	struct tune_envelope_pt *pt; /* wob_steps * rpm_steps */
	double *boundary_rpm;        /* per WOB row */
	int nw, nr;
};

/* rig supplies everything but the operating point. 0, or -1 with err. */
int tune_envelope_compute(const struct tune_rig *rig, const struct plant_params *pp,
			  const struct tune_envelope_opts *o, struct tune_envelope *env,
			  char err[TUNE_ERR_MAX]);

void tune_envelope_free(struct tune_envelope *env);

#endif
