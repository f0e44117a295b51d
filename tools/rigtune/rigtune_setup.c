/*
 * rigtune_setup.c - loading the configuration (every section, through
 * offline_config_load; the plant's and the controller's are used), the
 * operating point, the loop, and the
 * text/JSON report of the plant and the loop's elements.
 *
 * Invariants
 *  - Configuration problems exit 2 with cfg's "file:line: section.key:
 *    problem" (or the cross-key check's sentence) after "rigtune: ".
 *  - The operating point is the controller's set points unless --wob/--rpm
 *    are given; rpm = omega_setpoint * 60 / (2 pi).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tools/rigsim/plant_bit.h"
#include "tools/rigtune/rigtune_cli.h"
#include "tools/rigtune/tune_out.h"
#include "tools/rigtune/tune_plot.h"

int rt_setup(const struct rt_opts *o, struct rt_ctx *c)
{
	/* every section of the rig's files, loaded and checked the way every
	 * program loads them */
	char err[CFG_ERR_MAX];
	if (offline_config_load(&c->cfg, o->config, o->sets, o->nsets, err) < 0) {
		rt_err("%s", err);
		return RT_USAGE;
	}
	const double wob = o->have_wob ? o->wob_n : c->cfg.ctl.control.wob_setpoint_n;
	const double rpm =
		o->have_rpm ? o->rpm : c->cfg.ctl.control.omega_setpoint_rad_s * PLANT_RPM_PER_RAD_S;
	c->op_source = o->have_wob && o->have_rpm ? "--wob/--rpm"
		       : o->have_wob || o->have_rpm
			       ? "--wob/--rpm and control set points"
			       : "control.wob_setpoint_n, control.omega_setpoint_rad_s";
	char terr[TUNE_ERR_MAX];
	if (tune_rig_from_params(&c->cfg.plant, &c->cfg.ctl, wob, rpm, &c->rig, terr) < 0) {
		rt_err("%s", terr);
		return RT_USAGE;
	}
	if (tune_rig_plant_tf(&c->rig, &c->g, terr) < 0) {
		rt_err("loop model: %s", terr);
		return RT_FAIL;
	}
	struct tune_tf l;
	if (tune_kc_apply(&c->g, 1.0, 0.0, &l) < 0 || tune_tf_check(&l, terr) < 0) {
		rt_err("loop model: K (s + zc) G(s) %s: with axial.mode = force and no telemetry "
		       "hold the derivative feedback reaches the bit unfiltered; analyse the rig "
		       "with axial.mode = steps (the WOB loop) or the hold on",
		       terr);
		return RT_USAGE;
	}
	return RT_OK;
}

void rt_design_opts(const struct rt_opts *o, const struct rt_ctx *c, struct tune_design_opts *d)
{
	*d = (struct tune_design_opts){ .grid_k = o->grid ? o->grid : 41,
					.grid_zc = o->grid ? o->grid : 41,
					.gm_min = o->gm_min,
					.seeds = 3,
					.sampled = &c->rig };
	tune_rig_window(&c->rig, &d->k_min, &d->k_max, &d->zc_min, &d->zc_max);
	if (o->k_range.set) {
		d->k_min = o->k_range.lo;
		d->k_max = o->k_range.hi;
	}
	if (o->zc_range.set) {
		d->zc_min = o->zc_range.lo;
		d->zc_max = o->zc_range.hi;
	}
}

const char *rt_prefix(const struct rt_opts *o, const char *verb)
{
	static char buf[64];
	if (o->out)
		return o->out;
	snprintf(buf, sizeof buf, "rigtune-%s", verb);
	return buf;
}

FILE *rt_open(const char *prefix, const char *suffix, char *path, size_t n)
{
	char err[TUNE_ERR_MAX];
	if (tune_out_path(path, n, prefix, suffix, err) < 0) {
		rt_err("%s", err);
		return NULL;
	}
	FILE *f = tune_out_open(path, err);
	if (!f)
		rt_err("%s", err);
	return f;
}

int rt_close(FILE *f, const char *path)
{
	char err[TUNE_ERR_MAX];
	if (tune_out_close(f, path, err) < 0) {
		rt_err("%s", err);
		return RT_FAIL;
	}
	return RT_OK;
}

int rt_plot(const char *prefix, rt_script_fn fn, const void *arg)
{
	char gp[1024], png[1024], err[TUNE_ERR_MAX];
	if (tune_out_path(png, sizeof png, prefix, ".png", err) < 0) {
		rt_err("%s", err);
		return RT_FAIL;
	}
	if (!tune_plot_path_ok(png)) {
		rt_err("%s: a plot path may not contain quotes or newlines", png);
		return RT_FAIL;
	}
	FILE *f = rt_open(prefix, ".gp", gp, sizeof gp);
	if (!f)
		return RT_FAIL;
	fn(f, png, arg);
	if (rt_close(f, gp) != RT_OK)
		return RT_FAIL;
	if (tune_plot_exec(gp, err) < 0) {
		rt_err("plot: %s", err);
		return RT_FAIL;
	}
	return RT_OK;
}

int rt_finish(int code)
{
	char err[TUNE_ERR_MAX];
	if (tune_out_stdout_check(err) < 0) {
		rt_err("%s", err);
		return RT_FAIL;
	}
	return code;
}

const char *rt_num(char *buf, size_t n, double v)
{
	if (isnan(v))
		snprintf(buf, n, "none");
	else if (isinf(v))
		snprintf(buf, n, "%sinf", v < 0 ? "-" : "");
	else
		snprintf(buf, n, "%.4g", v);
	return buf;
}

void rt_print_poly(const struct tune_poly *p)
{
	for (int i = 0; i <= p->deg; i++) {
		const int e = p->deg - i;
		const double c = p->c[i];
		if (c == 0.0 && p->deg > 0)
			continue;
		printf("%s", i ? (c < 0 ? " - " : " + ") : (c < 0 ? "-" : ""));
		if (fabs(c) != 1.0 || e == 0)
			printf("%.6g%s", fabs(c), e ? " " : "");
		if (e == 1)
			printf("s");
		else if (e > 1)
			printf("s^%d", e);
	}
}

static void print_quant(const struct tune_rig *r)
{
	if (r->omega2_lsb_rad_s == 0.0 && r->domega2_lsb_rad_s2 == 0.0) {
		printf("  quantisation: off\n");
		return;
	}
	printf("  quantisation: omega2 step %.4g rad/s, domega2 step %.4g rad/s^2 (a\n"
	       "                nonlinearity the linear loop leaves out)\n",
	       r->omega2_lsb_rad_s, r->domega2_lsb_rad_s2);
}

void rt_plant_print(const struct rt_ctx *c)
{
	const struct plant_linear *l = &c->rig.lin;
	const struct tune_rig *r = &c->rig;
	char b1[32];
	printf("Operating point  %.4g N, %.4g RPM (%.4g rad/s)   [%s]\n\n", l->wob_n, l->rpm,
	       l->omega_rad_s, c->op_source);
	printf("Linearisation (PHYSICS.md \"Linearisation\")\n");
	printf("  tau0             %.5g N·m   (equilibrium windup %.4g rad = %.1f°%s)\n",
	       l->tau0_nm, l->windup0_rad, l->windup0_rad * 180.0 / M_PI,
	       l->on_stop ? ", on the end stop" : "");
	printf("  a1               %.5g N·m/N\n", l->a1_nm_n);
	printf("  a2               %.5g N·m/RPM  =  %.5g N·m·s/rad (SI)\n", l->a2_nm_rpm,
	       l->a2_nms_rad);
	printf("  a2_SI + c2       %.5g N·m·s/rad%s\n", l->d_nms_rad,
	       l->d_nms_rad < 0 ? "   (negative damping: velocity weakening wins)" : "");
	printf("  open-loop poles  %.5g ± %.5gj 1/s", l->pole[0].re_s, l->pole[0].im_rad_s);
	if (l->pole[0].im_rad_s == 0.0)
		printf(" and %.5g 1/s (real)", l->pole[1].re_s);
	printf("\n  omega_n          %.5g rad/s (period %.4g s), damping ratio %.4g\n", l->wn_rad_s,
	       2.0 * M_PI / l->wn_rad_s, l->zeta);
	if (l->stable)
		printf("  verdict          STABLE: decay time constant %s s\n",
		       rt_num(b1, sizeof b1, -l->growth_time_s));
	else
		printf("  verdict          UNSTABLE: growth rate %.4g 1/s, e-folding time %s s "
		       "(stick-slip expected)\n",
		       l->sigma_s, rt_num(b1, sizeof b1, l->growth_time_s));
	printf("\nLoop  L(s) = K (s + zc) G_p(s) G_s(s) G_a(s),  negative feedback: 1 + L = 0\n");
	struct tune_poly pn, pd;
	tune_poly_set(&pn, l->gp_num, 2);
	tune_poly_set(&pd, l->gp_den, 3);
	printf("  G_p(s) = (");
	rt_print_poly(&pn);
	printf(") / (");
	rt_print_poly(&pd);
	printf(")   (rad/s)/N\n");
	printf("  G_s(s) = ");
	if (r->hold_s > 0.0)
		printf("ZOH(T = %.4g s) · ", r->hold_s);
	printf("e^(-%.5g s)   (t_d %.5g s + sampling %.4g s)\n", r->t_d_s + r->t_smp_s, r->t_d_s,
	       r->t_smp_s);
	printf("  G_a(s) = ");
	if (r->wob_loop) {
		const double a = r->k_ax_n_m * r->wob_kp_m_s_per_n;
		const double b = r->k_ax_n_m * r->wob_ki_m_s2_per_n;
		printf("(%.5g s + %.5g) / (s^2 + %.5g s + %.5g)", a, b, a, b);
	} else {
		printf("1");
	}
	if (r->t_a_s > 0.0)
		printf(" · e^(-%.5g s)", r->t_a_s);
	if (r->wob_loop)
		printf("   (WOB PI closed, k_ax %.4g N/m)\n", r->k_ax_n_m);
	else
		printf("   (axial force mode: WOB prescribed)\n");
	print_quant(r);
}

static void pole_json(struct tune_json *j, double re, double im)
{
	tune_json_obj(j, NULL);
	tune_json_num(j, "re_per_s", re);
	tune_json_num(j, "im_rad_s", im);
	tune_json_obj_end(j);
}

void rt_plant_json(struct tune_json *j, const struct rt_ctx *c)
{
	const struct plant_linear *l = &c->rig.lin;
	const struct tune_rig *r = &c->rig;
	tune_json_obj(j, "operating_point");
	tune_json_num(j, "wob_n", l->wob_n);
	tune_json_num(j, "rpm", l->rpm);
	tune_json_num(j, "omega_rad_s", l->omega_rad_s);
	tune_json_str(j, "source", c->op_source);
	tune_json_obj_end(j);
	tune_json_obj(j, "linearisation");
	tune_json_num(j, "tau0_nm", l->tau0_nm);
	tune_json_num(j, "windup0_rad", l->windup0_rad);
	tune_json_bool(j, "on_end_stop", l->on_stop);
	tune_json_num(j, "a1_nm_per_n", l->a1_nm_n);
	tune_json_num(j, "a2_nm_per_rpm", l->a2_nm_rpm);
	tune_json_num(j, "a2_nm_s_per_rad", l->a2_nms_rad);
	tune_json_num(j, "damping_nm_s_per_rad", l->d_nms_rad);
	tune_json_num(j, "stiffness_nm_per_rad", l->k_nm_rad);
	tune_json_num(j, "j2_kg_m2", l->j2_kg_m2);
	tune_json_num(j, "wn_rad_s", l->wn_rad_s);
	tune_json_num(j, "zeta", l->zeta);
	tune_json_arr(j, "poles");
	pole_json(j, l->pole[0].re_s, l->pole[0].im_rad_s);
	pole_json(j, l->pole[1].re_s, l->pole[1].im_rad_s);
	tune_json_arr_end(j);
	tune_json_num(j, "growth_rate_per_s", l->sigma_s);
	tune_json_num(j, "growth_time_s", l->growth_time_s);
	tune_json_bool(j, "stable", l->stable);
	tune_json_obj_end(j);
	tune_json_obj(j, "loop");
	tune_json_str(j, "convention", "1 + L = 0, L = K (s + zc) Gp Gs Ga");
	tune_json_num(j, "hold_s", r->hold_s);
	tune_json_num(j, "t_d_s", r->t_d_s);
	tune_json_num(j, "t_sample_s", r->t_smp_s);
	tune_json_num(j, "t_a_s", r->t_a_s);
	tune_json_bool(j, "wob_loop", r->wob_loop);
	tune_json_num(j, "k_ax_n_per_m", r->k_ax_n_m);
	tune_json_num(j, "wob_kp_m_s_per_n", r->wob_kp_m_s_per_n);
	tune_json_num(j, "wob_ki_m_s2_per_n", r->wob_ki_m_s2_per_n);
	tune_json_num(j, "omega2_quant_step_rad_s", r->omega2_lsb_rad_s);
	tune_json_num(j, "domega2_quant_step_rad_s2", r->domega2_lsb_rad_s2);
	tune_json_obj_end(j);
}
