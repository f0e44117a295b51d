/*
 * rigtune_misc.c - `rigtune margins` (any rational transfer function with
 * a delay: the textbook check of the numerics) and `rigtune paper` (the
 * paper's Table 1 and its inconsistencies).
 *
 * Invariants
 *  - margins runs exactly tune_tf_from_strings() then
 *    tune_margins_compute(), the path tests/rigtune/test_tune_margins.c
 *    checks against the textbook values.
 *  - Exit status of margins: 0 when computed, whatever the verdict; 2 on
 *    bad coefficients.
 */
#include <math.h>
#include <stdio.h>

#include "tools/rigtune/rigtune_cli.h"
#include "tools/rigtune/tune_margins.h"
#include "tools/rigtune/tune_paper.h"

static void poly_json(struct tune_json *j, const char *key, const struct tune_poly *p)
{
	tune_json_arr(j, key);
	for (int i = 0; i <= p->deg; i++)
		tune_json_num(j, NULL, p->c[i]);
	tune_json_arr_end(j);
}

static void margins_text(const struct tune_tf *tf, const struct tune_margins *m)
{
	char b[32], c[32];
	printf("L(s) = (");
	rt_print_poly(&tf->num);
	printf(") / (");
	rt_print_poly(&tf->den);
	printf(")");
	if (tf->delay_s[0] > 0.0)
		printf(" · e^(-%.6g s)", tf->delay_s[0]);
	printf("\nopen-loop poles: %d in the right half plane, %d on the imaginary axis\n",
	       m->ny.p_rhp, m->ny.p_axis);
	if (m->ny.marginal)
		printf("closed loop (1 + L = 0): MARGINAL: a pole on the imaginary axis\n");
	else
		printf("closed loop (1 + L = 0): %s (Nyquist: %d clockwise encirclements of -1, "
		       "Z = N + P = %d)\n",
		       m->stable ? "stable" : "UNSTABLE", m->ny.n_cw, m->ny.z_rhp);
	if (isinf(m->gm))
		printf("gain margin   inf (no phase crossover)\n");
	else
		printf("gain margin   %.4g (%.2f dB) at %.4g rad/s  [may rise %s, fall %s]\n",
		       m->gm, tune_db(m->gm), m->w_gm_rad_s, rt_num(b, sizeof b, m->gm_up),
		       rt_num(c, sizeof c, m->gm_down));
	if (isnan(m->pm_deg))
		printf("phase margin  none (|L| never crosses 1)\n");
	else
		printf("phase margin  %.4g° at %.4g rad/s\n", m->pm_deg, m->w_pm_rad_s);
	if (m->stable)
		printf("delay margin  %s s%s\n", rt_num(b, sizeof b, m->dm_s),
		       isfinite(m->dm_s) ? "" : " (|L| never crosses 1)");
	for (int i = 0; i < m->n_real; i++)
		printf("  L real at %.6g rad/s: critical gain %.6g\n", m->real[i].w_rad_s,
		       m->real[i].k);
	for (int i = 0; i < m->n_gc; i++)
		printf("  |L| = 1 at %.6g rad/s: phase margin %.6g°, delay margin %.6g s\n",
		       m->gc[i].w_rad_s, m->gc[i].pm_deg, m->gc[i].dm_s);
	if (m->truncated)
		printf("  (more crossings than listed)\n");
}

static void margins_json(const struct tune_tf *tf, const struct tune_margins *m)
{
	struct tune_json j;
	tune_json_begin(&j, stdout);
	poly_json(&j, "num", &tf->num);
	poly_json(&j, "den", &tf->den);
	tune_json_num(&j, "delay_s", tf->delay_s[0]);
	tune_json_bool(&j, "stable", m->stable);
	tune_json_bool(&j, "marginal", m->ny.marginal);
	tune_json_int(&j, "rhp_open_loop_poles", m->ny.p_rhp);
	tune_json_int(&j, "axis_open_loop_poles", m->ny.p_axis);
	tune_json_int(&j, "encirclements_cw", m->ny.n_cw);
	tune_json_int(&j, "rhp_closed_loop_poles", m->ny.z_rhp);
	tune_json_num(&j, "gain_margin", m->gm);
	tune_json_num(&j, "gain_margin_db", tune_db(m->gm));
	tune_json_num(&j, "w_gain_margin_rad_s", m->w_gm_rad_s);
	tune_json_num(&j, "gain_margin_up", m->gm_up);
	tune_json_num(&j, "gain_margin_down", m->gm_down);
	tune_json_num(&j, "phase_margin_deg", m->pm_deg);
	tune_json_num(&j, "w_phase_margin_rad_s", m->w_pm_rad_s);
	tune_json_num(&j, "delay_margin_s", m->dm_s);
	tune_json_num(&j, "w_delay_margin_rad_s", m->w_dm_rad_s);
	tune_json_arr(&j, "real_axis_crossings");
	for (int i = 0; i < m->n_real; i++) {
		tune_json_obj(&j, NULL);
		tune_json_num(&j, "w_rad_s", m->real[i].w_rad_s);
		tune_json_num(&j, "critical_gain", m->real[i].k);
		tune_json_obj_end(&j);
	}
	tune_json_arr_end(&j);
	tune_json_arr(&j, "gain_crossovers");
	for (int i = 0; i < m->n_gc; i++) {
		tune_json_obj(&j, NULL);
		tune_json_num(&j, "w_rad_s", m->gc[i].w_rad_s);
		tune_json_num(&j, "phase_margin_deg", m->gc[i].pm_deg);
		tune_json_num(&j, "delay_margin_s", m->gc[i].dm_s);
		tune_json_obj_end(&j);
	}
	tune_json_arr_end(&j);
	tune_json_end(&j);
}

int rt_margins(const struct rt_opts *o)
{
	if (!o->num || !o->den) {
		rt_err("margins: --num and --den are required (see rigtune margins --help)");
		return RT_USAGE;
	}
	struct tune_tf tf;
	struct tune_margins m;
	char err[TUNE_ERR_MAX];
	if (tune_tf_from_strings(o->num, o->den, o->delay_s, &tf, err) < 0) {
		rt_err("margins: %s", err);
		return RT_USAGE;
	}
	bool zero = true;
	for (int i = 0; i <= tf.num.deg; i++)
		zero = zero && tf.num.c[i] == 0.0;
	if (zero) {
		rt_err("margins: --num: every coefficient is zero: L(s) = 0 has no margins (give the "
		       "loop's numerator)");
		return RT_USAGE;
	}
	if (tune_margins_compute(&tf, &m, err) < 0) {
		rt_err("margins: %s", err);
		return RT_FAIL;
	}
	if (o->json)
		margins_json(&tf, &m);
	else
		margins_text(&tf, &m);
	return RT_OK;
}

int rt_paper(const struct rt_opts *o)
{
	const struct tune_paper_col *t = tune_paper_table();
	struct tune_paper_derived d[TUNE_PAPER_NCOLS];
	char find[TUNE_PAPER_MAXFIND][TUNE_PAPER_LINE];
	for (int i = 0; i < TUNE_PAPER_NCOLS; i++)
		tune_paper_derive(&t[i], &d[i]);
	const size_t nf = tune_paper_findings(find, TUNE_PAPER_MAXFIND);
	if (o->json) {
		struct tune_json j;
		tune_json_begin(&j, stdout);
		tune_json_arr(&j, "columns");
		for (int i = 0; i < TUNE_PAPER_NCOLS; i++) {
			tune_json_obj(&j, NULL);
			tune_json_str(&j, "name", t[i].name);
			tune_json_str(&j, "source", t[i].source);
			tune_json_num(&j, "k_t_nm_per_rad", t[i].k_t_nm_per_rad);
			tune_json_num(&j, "j2_kg_m2", t[i].j2_kg_m2);
			tune_json_num(&j, "wn_listed_hz_as_printed", t[i].wn_listed);
			tune_json_num(&j, "t_delay_s", t[i].t_delay_s);
			tune_json_num(&j, "hold_s", t[i].hold_s);
			tune_json_num(&j, "wn_rad_s", d[i].wn_rad_s);
			tune_json_num(&j, "wn_hz", d[i].wn_hz);
			tune_json_num(&j, "period_s", d[i].period_s);
			tune_json_num(&j, "wn_t_delay_rad", d[i].wn_td_rad);
			tune_json_obj_end(&j);
		}
		tune_json_arr_end(&j);
		tune_json_arr(&j, "findings");
		for (size_t i = 0; i < nf; i++)
			tune_json_str(&j, NULL, find[i]);
		tune_json_arr_end(&j);
		tune_json_end(&j);
		return RT_OK;
	}
	printf("The paper's Table 1 (\"Drill-string Model Parameters\") and what follows "
	       "from it\n\n");
	printf("  %-26s", "");
	for (int i = 0; i < TUNE_PAPER_NCOLS; i++)
		printf(" %18s", t[i].name);
	printf("\n");
	char b[32];
#define ROW(label, expr)                                                                           \
	do {                                                                                       \
		printf("  %-26s", label);                                                          \
		for (int i = 0; i < TUNE_PAPER_NCOLS; i++)                                         \
			printf(" %18s", rt_num(b, sizeof b, (expr)));                              \
		printf("\n");                                                                      \
	} while (0)
	ROW("k_t (N m/rad)", t[i].k_t_nm_per_rad);
	ROW("J2 (kg m^2)", t[i].j2_kg_m2);
	ROW("t_delay (s)", t[i].t_delay_s);
	ROW("T (s)", t[i].hold_s);
	ROW("omega_n listed (\"Hz\")", t[i].wn_listed);
	ROW("sqrt(k_t/J2) (rad/s)", d[i].wn_rad_s);
	ROW("sqrt(k_t/J2)/2pi (Hz)", d[i].wn_hz);
	ROW("listed / derived rad/s", d[i].listed_over_rad_s);
	ROW("listed / derived Hz", d[i].listed_over_hz);
	ROW("period 2pi/omega_n (s)", d[i].period_s);
	ROW("omega_n t_delay (rad)", d[i].wn_td_rad);
#undef ROW
	printf("\nInconsistencies\n");
	for (size_t i = 0; i < nf; i++)
		printf("  %zu. %s\n", i + 1, find[i]);
	return RT_OK;
}
