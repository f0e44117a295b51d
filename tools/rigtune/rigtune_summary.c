/*
 * rigtune_summary.c - the default verb (linearisation, loop, configured
 * design, recommended design) and `check K ZC`.
 *
 * Invariants
 *  - The recommendation is tune_design_run's, on the same loop model the
 *    other verbs use; when none meets the margin the output says so in a
 *    sentence (and in recommended.message) and the exit status is 1.
 *  - JSON field names of the recommendation are an interface (the
 *    mitigation test reads them): recommended.exists,
 *    recommended.k_n_s2_per_rad, recommended.zc_per_s.
 */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "tools/rigtune/rigtune_cli.h"

static void message(const struct tune_design *d, const struct tune_design_opts *o, char *buf,
		    size_t n)
{
	if (d->found)
		snprintf(buf, n, "recommended design: decay rate %.4g 1/s with gain margin %.4g",
			 d->decay_per_s, d->m.gm);
	else if (d->any_stable)
		snprintf(buf, n,
			 "no design in the window meets a gain margin of %.3g both ways; the best "
			 "stabilising design found (K = %.5g, zc = %.5g) has gain margin %.3g",
			 o->gm_min, d->best_k_n_s2_per_rad, d->best_zc_per_s, d->best_gm);
	else
		snprintf(buf, n,
			 "no stabilising design exists in the window K %.4g..%.4g N s^2/rad, zc "
			 "%.4g..%.4g 1/s: K (s + zc) cannot stabilise this loop there",
			 o->k_min, o->k_max, o->zc_min, o->zc_max);
}

static void search_json(struct tune_json *j, const struct tune_design *d,
			const struct tune_design_opts *o)
{
	tune_json_obj(j, "search");
	tune_json_num(j, "k_min", o->k_min);
	tune_json_num(j, "k_max", o->k_max);
	tune_json_num(j, "zc_min", o->zc_min);
	tune_json_num(j, "zc_max", o->zc_max);
	tune_json_int(j, "grid_k", o->grid_k);
	tune_json_int(j, "grid_zc", o->grid_zc);
	tune_json_int(j, "stable_grid_points", d->n_stable);
	tune_json_int(j, "evaluations", d->evaluations);
	tune_json_obj_end(j);
}

static void print_recommended(const struct tune_design *d, const struct tune_design_opts *o,
			      const struct rt_design_report *rec, const struct rt_ctx *c,
			      const char *msg)
{
	printf("\nRecommended design: largest closed-loop decay rate with gain margin >= %.3g "
	       "both ways\n",
	       o->gm_min);
	printf("  search: K %.4g..%.4g N·s²/rad, zc %.4g..%.4g 1/s, grid %d x %d (%d stable), "
	       "%d margin evaluations\n",
	       o->k_min, o->k_max, o->zc_min, o->zc_max, o->grid_k, o->grid_zc, d->n_stable,
	       d->evaluations);
	if (!rec) {
		printf("  %s\n", msg);
		return;
	}
	rt_design_print(rec, "  Design");
	const double complex kc =
		d->k_n_s2_per_rad * (CMPLX(0.0, c->rig.lin.wn_rad_s) + d->zc_per_s);
	printf("  correction at omega_n: |K (j omega_n + zc)| = %.4g N per rad/s of bit-speed "
	       "oscillation\n",
	       cabs(kc));
	printf("  to use it: --set control.feedback_k_n_s2_per_rad=%.6g --set "
	       "control.feedback_zc_per_s=%.6g\n",
	       d->k_n_s2_per_rad, d->zc_per_s);
}

int rt_summary(const struct rt_opts *o)
{
	struct rt_ctx c;
	int rc = rt_setup(o, &c);
	if (rc != RT_OK)
		return rc;
	struct rt_design_report *cfg = NULL, *rec = NULL;
	if ((rc = rt_design_analyse(&c, c.rig.k_n_s2_per_rad, c.rig.zc_per_s, &cfg)) != RT_OK)
		return rc;
	struct tune_design_opts dopt;
	rt_design_opts(o, &c, &dopt);
	struct tune_design d;
	char err[TUNE_ERR_MAX], msg[TUNE_ERR_MAX];
	if (tune_design_run(&c.g, &dopt, &d, err) < 0) {
		rt_err("design search: %s", err);
		rt_design_free(cfg);
		return RT_FAIL;
	}
	if (d.found && rt_design_analyse(&c, d.k_n_s2_per_rad, d.zc_per_s, &rec) != RT_OK) {
		rt_design_free(cfg);
		return RT_FAIL;
	}
	message(&d, &dopt, msg, sizeof msg);
	if (o->json) {
		struct tune_json j;
		tune_json_begin(&j, stdout);
		tune_json_str(&j, "config", o->config ? o->config : "(defaults)");
		rt_plant_json(&j, &c);
		rt_design_json(&j, "configured", cfg);
		tune_json_obj(&j, "recommended");
		tune_json_bool(&j, "exists", d.found);
		tune_json_bool(&j, "any_stabilising", d.any_stable || d.found);
		tune_json_num(&j, "gm_min", dopt.gm_min);
		tune_json_str(&j, "message", msg);
		if (rec) {
			rt_design_json_fields(&j, rec);
		} else {
			tune_json_null(&j, "k_n_s2_per_rad");
			tune_json_null(&j, "zc_per_s");
		}
		if (!d.found && d.any_stable) {
			tune_json_obj(&j, "best_stabilising");
			tune_json_num(&j, "k_n_s2_per_rad", d.best_k_n_s2_per_rad);
			tune_json_num(&j, "zc_per_s", d.best_zc_per_s);
			tune_json_num(&j, "decay_rate_per_s", d.best_decay_per_s);
			tune_json_num(&j, "gain_margin", d.best_gm);
			tune_json_obj_end(&j);
		}
		search_json(&j, &d, &dopt);
		tune_json_obj_end(&j);
		tune_json_end(&j);
	} else {
		printf("rigtune: %s\n", o->config ? o->config : "built-in defaults");
		rt_plant_print(&c);
		printf("\n");
		rt_design_print(cfg, "Configured design");
		print_recommended(&d, &dopt, rec, &c, msg);
	}
	rt_design_free(cfg);
	rt_design_free(rec);
	return d.found ? RT_OK : RT_FAIL;
}

static int parse_num(const char *name, const char *s, double *v)
{
	char *end;
	*v = strtod(s, &end);
	if (end == s || *end || !isfinite(*v)) {
		rt_err("check: %s: expected a number, got \"%s\"", name, s);
		return -1;
	}
	return 0;
}

int rt_check(const struct rt_opts *o)
{
	double k, zc;
	if (parse_num("K", o->pos[0], &k) < 0 || parse_num("ZC", o->pos[1], &zc) < 0)
		return RT_USAGE;
	struct rt_ctx c;
	int rc = rt_setup(o, &c);
	if (rc != RT_OK)
		return rc;
	struct rt_design_report *r;
	if ((rc = rt_design_analyse(&c, k, zc, &r)) != RT_OK)
		return rc;
	const bool stable = rt_design_stable(r);
	if (o->json) {
		struct tune_json j;
		tune_json_begin(&j, stdout);
		tune_json_str(&j, "config", o->config ? o->config : "(defaults)");
		rt_plant_json(&j, &c);
		rt_design_json(&j, "design", r);
		tune_json_end(&j);
	} else {
		rt_plant_print(&c);
		printf("\n");
		rt_design_print(r, "Design");
		printf("\nverdict: %s\n", stable ? "STABLE" : "UNSTABLE");
	}
	rt_design_free(r);
	return stable ? RT_OK : RT_FAIL;
}
