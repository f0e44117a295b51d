/*
 * rigtune_report.c - the analysis of one design (K, zc), shared by the
 * summary and `check`: margins with the exact delays and with the paper's
 * Padé-2, closed-loop poles, and their text and JSON reports.
 *
 * Invariants
 *  - The verdict is the exact-delay Nyquist count; the poles are printed
 *    beside it and a disagreement between the two is reported, never hidden.
 *  - The Padé-2 column is the paper's model analysed exactly (its poles are
 *    the roots of its rational characteristic polynomial).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "tools/rigtune/rigtune_cli.h"
#include "tools/rigtune/tune_clpoles.h"
#include "tools/rigtune/tune_sampled.h"

struct rt_design_report {
	double k, zc;
	struct tune_margins m, m2; /* exact, Padé-2 */
	struct tune_clpoles cl, cl2;
	struct tune_sampled sd; /* exact sampled-data loop (hold on) */
};

int rt_design_analyse(const struct rt_ctx *c, double k, double zc, struct rt_design_report **out)
{
	struct rt_design_report *r = calloc(1, sizeof *r);
	char err[TUNE_ERR_MAX];
	struct tune_tf l, l2;
	if (!r) {
		rt_err("out of memory");
		return RT_FAIL;
	}
	r->k = k;
	r->zc = zc;
	if (tune_kc_apply(&c->g, k, zc, &l) < 0 || tune_tf_pade2(&l, &l2) < 0) {
		rt_err("loop degree overflow");
		goto fail;
	}
	if (tune_margins_compute(&l, &r->m, err) < 0 ||
	    tune_margins_compute(&l2, &r->m2, err) < 0 ||
	    tune_clpoles_compute(&l, 1.0, &r->cl, err) < 0 ||
	    tune_clpoles_compute(&l2, 1.0, &r->cl2, err) < 0 ||
	    tune_sampled_analyse(&c->rig, k, zc, &r->sd, err) < 0) {
		rt_err("design K = %g, zc = %g: %s", k, zc, err);
		goto fail;
	}
	*out = r;
	return RT_OK;
fail:
	free(r);
	return RT_FAIL;
}

void rt_design_free(struct rt_design_report *r)
{
	free(r);
}

bool rt_design_stable(const struct rt_design_report *r)
{
	return r->m.stable && (!r->sd.applies || r->sd.stable);
}

double rt_design_decay(const struct rt_design_report *r)
{
	const double d = -r->cl.abscissa_s;
	return r->sd.applies ? fmin(d, r->sd.decay_per_s) : d;
}

static const char *verdict(const struct tune_margins *m, char *buf, size_t n)
{
	if (m->ny.marginal)
		snprintf(buf, n, "MARGINAL (pole on the axis)");
	else
		snprintf(buf, n, "%s (Z = %d, P = %d)", m->stable ? "stable" : "UNSTABLE",
			 m->ny.z_rhp, m->ny.p_rhp);
	return buf;
}

static const char *gm_text(double gm, double w, char *buf, size_t n)
{
	if (isinf(gm))
		snprintf(buf, n, "inf");
	else
		snprintf(buf, n, "%.4g (%.2f dB) at %.4g rad/s", gm, 20.0 * log10(gm), w);
	return buf;
}

static const char *pm_text(double pm, double w, char *buf, size_t n)
{
	if (isnan(pm))
		snprintf(buf, n, "none (|L| never 1)");
	else
		snprintf(buf, n, "%.4g° at %.4g rad/s", pm, w);
	return buf;
}

static const char *dm_text(const struct tune_margins *m, char *buf, size_t n)
{
	if (!m->stable)
		snprintf(buf, n, "none (unstable)");
	else if (isinf(m->dm_s))
		snprintf(buf, n, "inf");
	else
		snprintf(buf, n, "%.4g s at %.4g rad/s", m->dm_s, m->w_dm_rad_s);
	return buf;
}

static void row(const char *name, const char *a, const char *b)
{
	printf("  %-16s %-36s %s\n", name, a, b);
}

static void print_poles(const struct tune_clpoles *cl, int max)
{
	int shown = 0;
	for (int i = 0; i < cl->n && shown < max; i++) {
		const double complex p = cl->pole[i];
		if (cimag(p) < 0.0)
			continue; /* the conjugate of the previous one */
		if (cimag(p) > 0.0)
			printf("%s%.4g ± %.4gj%s", shown ? ", " : "", creal(p), cimag(p),
			       cl->exact[i] ? "" : "*");
		else
			printf("%s%.4g%s", shown ? ", " : "", creal(p), cl->exact[i] ? "" : "*");
		shown++;
	}
	printf("\n");
}

void rt_design_print(const struct rt_design_report *r, const char *title)
{
	char a[96], b[96];
	printf("%s  K = %.5g N·s²/rad, zc = %.5g 1/s  (K·zc = %.5g N·s/rad)\n", title, r->k, r->zc,
	       r->k * r->zc);
	if (r->k == 0.0)
		printf("  K = 0: no feedback, the closed loop is the open loop\n");
	row("", "exact delays", "Padé-2 (paper)");
	row("closed loop", verdict(&r->m, a, sizeof a), verdict(&r->m2, b, sizeof b));
	row("gain margin", gm_text(r->m.gm, r->m.w_gm_rad_s, a, sizeof a),
	    gm_text(r->m2.gm, r->m2.w_gm_rad_s, b, sizeof b));
	row("  gain may rise", gm_text(r->m.gm_up, r->m.w_gm_up_rad_s, a, sizeof a),
	    gm_text(r->m2.gm_up, r->m2.w_gm_up_rad_s, b, sizeof b));
	row("  gain may fall", gm_text(r->m.gm_down, r->m.w_gm_down_rad_s, a, sizeof a),
	    gm_text(r->m2.gm_down, r->m2.w_gm_down_rad_s, b, sizeof b));
	row("phase margin", pm_text(r->m.pm_deg, r->m.w_pm_rad_s, a, sizeof a),
	    pm_text(r->m2.pm_deg, r->m2.w_pm_rad_s, b, sizeof b));
	row("delay margin", dm_text(&r->m, a, sizeof a), dm_text(&r->m2, b, sizeof b));
	snprintf(a, sizeof a, "%.4g 1/s", -r->cl.abscissa_s);
	snprintf(b, sizeof b, "%.4g 1/s", -r->cl2.abscissa_s);
	row("decay rate", a, b);
	printf("  rightmost poles (exact delays; Padé orders hold %d, delay %d, axial %d, "
	       "polished on the exact delays):\n    ",
	       r->cl.ord.zoh, r->cl.ord.delay[0], r->cl.ord.delay[1]);
	print_poles(&r->cl, 4);
	printf("  rightmost poles (Padé-2 model):\n    ");
	print_poles(&r->cl2, 4);
	if (r->sd.applies)
		printf("  sampled-data check (hold as a sampler, exact): %s, decay rate %.4g 1/s,\n"
		       "    rightmost pole |z| = %.4f (s = %.4g ± %.4gj); the ZOH model above %s\n",
		       r->sd.stable ? "stable" : "UNSTABLE", r->sd.decay_per_s, cabs(r->sd.z_max),
		       creal(r->sd.s_equiv), fabs(cimag(r->sd.s_equiv)),
		       r->sd.stable == r->m.stable ? "agrees on stability"
						   : "DISAGREES on stability: trust this one");
	if (r->cl.uncertain)
		printf("  note: the rightmost Padé root did not converge on the exact delays (*)\n");
	if (!r->m.ny.marginal && r->cl.n_rhp != r->m.ny.z_rhp)
		printf("  WARNING: the poles (%d in the right half plane) and the Nyquist count "
		       "(%d) disagree\n",
		       r->cl.n_rhp, r->m.ny.z_rhp);
}

static void margins_json(struct tune_json *j, const char *key, const struct tune_margins *m,
			 const struct tune_clpoles *cl)
{
	tune_json_obj(j, key);
	tune_json_bool(j, "stable", m->stable);
	tune_json_bool(j, "marginal", m->ny.marginal);
	tune_json_int(j, "rhp_closed_loop_poles", m->ny.z_rhp);
	tune_json_int(j, "rhp_open_loop_poles", m->ny.p_rhp);
	tune_json_int(j, "encirclements_cw", m->ny.n_cw);
	tune_json_num(j, "gain_margin", m->gm);
	tune_json_num(j, "gain_margin_db", tune_db(m->gm));
	tune_json_num(j, "w_gain_margin_rad_s", m->w_gm_rad_s);
	tune_json_num(j, "gain_margin_up", m->gm_up);
	tune_json_num(j, "w_gain_margin_up_rad_s", m->w_gm_up_rad_s);
	tune_json_num(j, "gain_margin_down", m->gm_down);
	tune_json_num(j, "w_gain_margin_down_rad_s", m->w_gm_down_rad_s);
	tune_json_num(j, "phase_margin_deg", m->pm_deg);
	tune_json_num(j, "w_phase_margin_rad_s", m->w_pm_rad_s);
	tune_json_num(j, "delay_margin_s", m->dm_s);
	tune_json_num(j, "w_delay_margin_rad_s", m->w_dm_rad_s);
	tune_json_num(j, "decay_rate_per_s", -cl->abscissa_s);
	tune_json_arr(j, "poles");
	for (int i = 0; i < cl->n && i < 8; i++) {
		tune_json_obj(j, NULL);
		tune_json_num(j, "re_per_s", creal(cl->pole[i]));
		tune_json_num(j, "im_rad_s", cimag(cl->pole[i]));
		tune_json_bool(j, "exact", cl->exact[i]);
		tune_json_obj_end(j);
	}
	tune_json_arr_end(j);
	tune_json_obj_end(j);
}

void rt_design_json_fields(struct tune_json *j, const struct rt_design_report *r)
{
	tune_json_num(j, "k_n_s2_per_rad", r->k);
	tune_json_num(j, "zc_per_s", r->zc);
	tune_json_bool(j, "stable", rt_design_stable(r));
	tune_json_num(j, "decay_rate_per_s", rt_design_decay(r));
	margins_json(j, "exact", &r->m, &r->cl);
	margins_json(j, "pade2", &r->m2, &r->cl2);
	tune_json_obj(j, "sampled");
	tune_json_bool(j, "applies", r->sd.applies);
	tune_json_bool(j, "stable", r->sd.stable);
	tune_json_num(j, "decay_rate_per_s", r->sd.applies ? r->sd.decay_per_s : NAN);
	tune_json_num(j, "z_max_abs", r->sd.applies ? cabs(r->sd.z_max) : NAN);
	tune_json_obj_end(j);
	tune_json_obj(j, "pade_orders");
	tune_json_int(j, "hold", r->cl.ord.zoh);
	tune_json_int(j, "delay", r->cl.ord.delay[0]);
	tune_json_int(j, "axial_delay", r->cl.ord.delay[1]);
	tune_json_obj_end(j);
}

void rt_design_json(struct tune_json *j, const char *key, const struct rt_design_report *r)
{
	tune_json_obj(j, key);
	rt_design_json_fields(j, r);
	tune_json_obj_end(j);
}
