/*
 * tune_envelope.c - growth rate over a WOB x RPM grid (tune_envelope.h).
 *
 * Invariants
 *  - The rig passed in is copied; only the copy is re-linearised.
 *  - A closed-loop point is stable only when the closed-loop poles and the
 *    Nyquist count agree (as in tune_design).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "tools/rigtune/tune_clpoles.h"
#include "tools/rigtune/tune_envelope.h"
#include "tools/rigtune/tune_nyquist.h"

static double sigma_at(struct tune_rig *r, const struct plant_params *pp, double wob, double rpm,
		       char err[TUNE_ERR_MAX])
{
	if (tune_rig_move(r, pp, wob, rpm, err) < 0)
		return NAN;
	return r->lin.sigma_s;
}

/* RPM in [lo, hi] where sigma changes sign (sigma(lo) sigma(hi) < 0). */
static double boundary(struct tune_rig *r, const struct plant_params *pp, double wob, double lo,
		       double hi, char err[TUNE_ERR_MAX])
{
	double slo = sigma_at(r, pp, wob, lo, err);
	for (int it = 0; it < 200 && hi - lo > 1e-6; it++) {
		const double mid = 0.5 * (lo + hi), sm = sigma_at(r, pp, wob, mid, err);
		if (!isfinite(sm))
			return NAN;
		if ((sm > 0.0) == (slo > 0.0)) {
			lo = mid;
			slo = sm;
		} else {
			hi = mid;
		}
	}
	return 0.5 * (lo + hi);
}

static int closed_point(const struct tune_rig *r, const struct tune_envelope_opts *o,
			struct tune_envelope_pt *p, char err[TUNE_ERR_MAX])
{
	struct tune_tf g, l;
	struct tune_clpoles cl;
	struct tune_nyquist ny;
	if (tune_rig_plant_tf(r, &g, err) < 0)
		return -1;
	if (tune_kc_apply(&g, o->k_n_s2_per_rad, o->zc_per_s, &l) < 0) {
		snprintf(err, TUNE_ERR_MAX, "loop degree overflow");
		return -1;
	}
	if (tune_clpoles_compute(&l, 1.0, &cl, err) < 0 ||
	    tune_nyquist_count(&l, 1.0, &ny, err) < 0)
		return -1;
	p->cl_sigma_s = cl.abscissa_s;
	p->stable = !cl.uncertain && cl.abscissa_s < 0.0 && tune_nyquist_stable(&ny);
	return 0;
}

int tune_envelope_compute(const struct tune_rig *rig, const struct plant_params *pp,
			  const struct tune_envelope_opts *o, struct tune_envelope *env,
			  char err[TUNE_ERR_MAX])
{
	*env = (struct tune_envelope){ 0 };
	if (o->wob_steps < 1 || o->rpm_steps < 1 || !(o->wob_min_n > 0.0) ||
	    !(o->wob_max_n >= o->wob_min_n) || !(o->rpm_min > 0.0) || !(o->rpm_max >= o->rpm_min) ||
	    o->wob_steps * o->rpm_steps > 1000000) {
		snprintf(err, TUNE_ERR_MAX,
			 "envelope grid: need 0 < min <= max for WOB and RPM and "
			 "1 to 10^6 points");
		return -1;
	}
	env->nw = o->wob_steps;
	env->nr = o->rpm_steps;
	env->pt = calloc((size_t)env->nw * (size_t)env->nr, sizeof *env->pt);
	env->boundary_rpm = calloc((size_t)env->nw, sizeof *env->boundary_rpm);
	if (!env->pt || !env->boundary_rpm) {
		tune_envelope_free(env);
		snprintf(err, TUNE_ERR_MAX, "out of memory for the envelope grid");
		return -1;
	}
	struct tune_rig r = *rig;
	for (int i = 0; i < env->nw; i++) {
		const double wob = env->nw == 1 ? o->wob_min_n
						: o->wob_min_n + (o->wob_max_n - o->wob_min_n) * i /
									 (env->nw - 1);
		for (int j = 0; j < env->nr; j++) {
			const double rpm = env->nr == 1 ? o->rpm_min
							: o->rpm_min + (o->rpm_max - o->rpm_min) *
									       j / (env->nr - 1);
			struct tune_envelope_pt *p = &env->pt[i * env->nr + j];
			if (tune_rig_move(&r, pp, wob, rpm, err) < 0)
				goto fail;
			*p = (struct tune_envelope_pt){ .wob_n = wob,
							.rpm = rpm,
							.sigma_s = r.lin.sigma_s,
							.zeta = r.lin.zeta,
							.cl_sigma_s = NAN,
							.stable = r.lin.stable };
			if (o->closed && closed_point(&r, o, p, err) < 0)
				goto fail;
		}
		const double s0 = sigma_at(&r, pp, wob, o->rpm_min, err);
		const double s1 = sigma_at(&r, pp, wob, o->rpm_max, err);
		env->boundary_rpm[i] = (isfinite(s0) && isfinite(s1) && (s0 > 0.0) != (s1 > 0.0))
					       ? boundary(&r, pp, wob, o->rpm_min, o->rpm_max, err)
					       : NAN;
	}
	return 0;
fail:
	tune_envelope_free(env);
	return -1;
}

void tune_envelope_free(struct tune_envelope *env)
{
	free(env->pt);
	free(env->boundary_rpm);
	*env = (struct tune_envelope){ 0 };
}
