/*
 * tune_rig.c - the rig loop from the plant's and the controller's
 * parameters (tune_rig.h).
 *
 * Invariants
 *  - Reads only public names of the plant (plant_linearise, struct
 *    plant_params) and of the control library (struct ctl_params,
 *    ctl_params_delay_s, ctl_params_axial_delay_s): the one place to
 *    follow if their names shift.
 *  - The operating point is validated by plant_linearise (on bottom, turning).
 */
#include <math.h>
#include <stdio.h>

#include "tools/rigtune/tune_rig.h"

static double quant_step(bool on, int bits, double lo, double hi)
{
	if (!on || bits < 1)
		return 0.0;
	return (hi - lo) / (ldexp(1.0, bits) - 1.0);
}

int tune_rig_move(struct tune_rig *rig, const struct plant_params *pp, double wob_n, double rpm,
		  char err[TUNE_ERR_MAX])
{
	if (!(wob_n > 0.0) || !isfinite(wob_n) || !(rpm != 0.0) || !isfinite(rpm) ||
	    plant_linearise(&pp->rig, &pp->rock, wob_n, rpm, &rig->lin) < 0) {
		snprintf(err, TUNE_ERR_MAX,
			 "operating point %g N, %g RPM: the linearisation needs the bit on bottom "
			 "(WOB > 0) and turning (RPM != 0)",
			 wob_n, rpm);
		return -1;
	}
	return 0;
}

int tune_rig_from_params(const struct plant_params *pp, const struct ctl_params *cp, double wob_n,
			 double rpm, struct tune_rig *rig, char err[TUNE_ERR_MAX])
{
	*rig = (struct tune_rig){ 0 };
	if (tune_rig_move(rig, pp, wob_n, rpm, err) < 0)
		return -1;
	const struct ctl_control_params *c = &cp->control;
	const struct ctl_telemetry_params *t = &cp->telemetry;
	rig->wob_loop = pp->axial.mode != PLANT_AXIAL_FORCE;
	rig->k_ax_n_m = pp->axial.k_ax_n_m;
	rig->wob_kp_m_s_per_n = c->wob_kp_m_s_per_n;
	rig->wob_ki_m_s2_per_n = c->wob_ki_m_s2_per_n;
	rig->hold_s = t->hold ? t->hold_period_s : 0.0;
	rig->t_d_s = ctl_params_delay_s(t);
	rig->t_a_s = ctl_params_axial_delay_s(t);
	rig->t_smp_s = 0.5 / pp->sensors.gyro_rate_hz + 0.5 * c->period_s;
	rig->omega2_lsb_rad_s = quant_step(t->omega2_quant, t->omega2_bits, t->omega2_min_rad_s,
					   t->omega2_max_rad_s);
	rig->domega2_lsb_rad_s2 = quant_step(t->domega2_quant, t->domega2_bits,
					     t->domega2_min_rad_s2, t->domega2_max_rad_s2);
	rig->k_n_s2_per_rad = c->feedback_k_n_s2_per_rad;
	rig->zc_per_s = c->feedback_zc_per_s;
	struct tune_poly n, d;
	return tune_rig_wob_closed(rig, &n, &d, err);
}

int tune_rig_wob_closed(const struct tune_rig *rig, struct tune_poly *num, struct tune_poly *den,
			char err[TUNE_ERR_MAX])
{
	if (!rig->wob_loop) {
		tune_poly_const(num, 1.0);
		tune_poly_const(den, 1.0);
		return 0;
	}
	const double a = rig->k_ax_n_m * rig->wob_kp_m_s_per_n;
	const double b = rig->k_ax_n_m * rig->wob_ki_m_s2_per_n;
	if (!(a > 0.0) && !(b > 0.0)) {
		snprintf(
			err, TUNE_ERR_MAX,
			"control.wob_kp_m_s_per_n and control.wob_ki_m_s2_per_n are both 0: the WOB "
			"loop is open and the force path has no steady state");
		return -1;
	}
	if (b == 0.0) {
		tune_poly_const(num, a);
		tune_poly_linear(den, a);
		return 0;
	}
	const double nc[] = { a, b }, dc[] = { 1.0, a, b };
	tune_poly_set(num, nc, 2);
	tune_poly_set(den, dc, 3);
	return 0;
}

int tune_rig_plant_tf(const struct tune_rig *rig, struct tune_tf *g, char err[TUNE_ERR_MAX])
{
	struct tune_poly pn, pd, wn, wd;
	tune_poly_set(&pn, rig->lin.gp_num, 2);
	tune_poly_set(&pd, rig->lin.gp_den, 3);
	if (tune_rig_wob_closed(rig, &wn, &wd, err) < 0)
		return -1;
	struct tune_tf t;
	tune_tf_rational(&t, &pn, &pd);
	if (tune_poly_mul(&t.num, &wn, &t.num) < 0 || tune_poly_mul(&t.den, &wd, &t.den) < 0) {
		snprintf(err, TUNE_ERR_MAX, "loop degree overflow");
		return -1;
	}
	t.zoh_s = rig->hold_s;
	t.delay_s[0] = rig->t_d_s + rig->t_smp_s;
	t.delay_s[1] = rig->t_a_s;
	if (tune_tf_check(&t, err) < 0)
		return -1;
	*g = t;
	return 0;
}

void tune_rig_window(const struct tune_rig *rig, double *k_min, double *k_max, double *zc_min,
		     double *zc_max)
{
	const double kref = rig->lin.j2_kg_m2 / fabs(rig->lin.a1_nm_n);
	*k_min = -0.5 * kref;
	*k_max = 0.5 * kref;
	*zc_min = -10.0 * rig->lin.wn_rad_s;
	*zc_max = 10.0 * rig->lin.wn_rad_s;
}

int tune_kc_apply(const struct tune_tf *g, double k, double zc, struct tune_tf *out)
{
	struct tune_poly kc;
	tune_poly_linear(&kc, zc);
	tune_poly_scale(&kc, k);
	struct tune_tf t = *g;
	if (tune_poly_mul(&t.num, &kc, &t.num) < 0)
		return -1;
	*out = t;
	return 0;
}
