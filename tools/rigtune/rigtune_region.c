/*
 * rigtune_region.c - `rigtune region`: the D-decomposition of the (K, zc)
 * plane with each region tested (tune_dd.h), as CSV, PNG and a table.
 *
 * Invariants
 *  - CSV columns: PREFIX.csv  zc_per_s,k_lo,k_hi,k_test,rhp_poles,stable,marginal,region
 *                 PREFIX-locus.csv  w_rad_s,k_n_s2_per_rad,kzc_n_s_per_rad,zc_per_s
 *    (a blank line where the locus leaves the window, which gnuplot draws
 *    as a break).
 *  - The verdicts printed are the intervals' Nyquist counts; the plot
 *    draws them, it does not recompute them.
 */
#include <math.h>
#include <stdio.h>

#include "tools/rigtune/rigtune_cli.h"
#include "tools/rigtune/tune_dd.h"
#include "tools/rigtune/tune_plot.h"

struct region_plot {
	const char *csv, *locus;
	const struct tune_dd_opts *w;
	bool have_cfg, have_rec;
	double cfg_k, cfg_zc, rec_k, rec_zc;
};

static void region_script(FILE *f, const char *png, const void *arg)
{
	const struct region_plot *p = arg;
	tune_plot_preamble(f, png, 1000, 750);
	fprintf(f, "set title 'D-decomposition of (K, z_c), exact delays: each interval tested by "
		   "a Nyquist count'\n");
	fprintf(f, "set xlabel 'K (N·s²/rad)'\nset ylabel 'z_c (1/s)'\n");
	fprintf(f, "set xrange [%g:%g]\nset yrange [%g:%g]\n", p->w->k_min, p->w->k_max,
		p->w->zc_min, p->w->zc_max);
	fprintf(f, "set cblabel 'closed-loop poles in the right half plane'\n");
	fprintf(f, "set palette defined (0 '#1a9850', 1 '#fee08b', 2 '#fc8d59', 4 '#d73027', "
		   "8 '#7f0000')\n");
	fprintf(f, "set cbrange [0:8]\n");
	fprintf(f,
		"plot '%s' using 2:1:($3-$2):(0):5 skip 1 with vectors nohead lw 3 lc palette "
		"title 'intervals (colour: RHP poles)', "
		"'' using 2:($6 == 1 ? $1 : 1/0):($3-$2):(0) skip 1 with vectors nohead lw 4 "
		"lc rgb '#1a9850' title 'stable', "
		"'%s' using 2:4 skip 1 with lines lc 'black' lw 1 title 'boundary s = jω'",
		p->csv, p->locus);
	if (p->have_cfg)
		fprintf(f,
			", '+' using (%g):(%g) every ::0::0 with points pt 6 ps 2 lw 2 lc 'blue' "
			"title 'configured'",
			p->cfg_k, p->cfg_zc);
	if (p->have_rec)
		fprintf(f,
			", '+' using (%g):(%g) every ::0::0 with points pt 3 ps 2 lw 2 "
			"lc 'black' title 'recommended'",
			p->rec_k, p->rec_zc);
	fprintf(f, "\n");
}

static int write_csv(const char *prefix, const struct tune_dd *dd, char *csv, char *locus, size_t n)
{
	FILE *f = rt_open(prefix, ".csv", csv, n);
	if (!f)
		return RT_FAIL;
	fprintf(f, "zc_per_s,k_lo,k_hi,k_test,rhp_poles,stable,marginal,region\n");
	for (size_t i = 0; i < dd->niv; i++) {
		const struct tune_dd_interval *v = &dd->iv[i];
		fprintf(f, "%.9g,%.9g,%.9g,%.9g,%d,%d,%d,%d\n", v->zc, v->k_lo, v->k_hi, v->k_test,
			v->z_rhp, !v->marginal && v->z_rhp == 0, v->marginal, v->region);
	}
	if (rt_close(f, csv) != RT_OK)
		return RT_FAIL;
	f = rt_open(prefix, "-locus.csv", locus, n);
	if (!f)
		return RT_FAIL;
	fprintf(f, "w_rad_s,k_n_s2_per_rad,kzc_n_s_per_rad,zc_per_s\n");
	for (size_t i = 0; i < dd->nlocus; i++) {
		const struct tune_dd_locus_pt *p = &dd->locus[i];
		if (isnan(p->k))
			fprintf(f, "\n");
		else
			fprintf(f, "%.9g,%.9g,%.9g,%.9g\n", p->w_rad_s, p->k, p->kzc, p->zc);
	}
	return rt_close(f, locus);
}

static void print_table(const struct tune_dd *dd, const struct tune_dd_opts *w)
{
	printf("D-decomposition of K (s + zc): window K %.4g..%.4g N·s²/rad, zc %.4g..%.4g 1/s, "
	       "%d rows; %zu intervals in %zu regions\n",
	       w->k_min, w->k_max, w->zc_min, w->zc_max, w->rows, dd->niv, dd->nrg);
	printf("boundaries: complex roots s = jω (the locus)%s",
	       dd->real_root_boundary ? "" : "\n");
	if (dd->real_root_boundary)
		printf(", real root s = 0 on K·zc = %.5g N·s/rad\n", dd->real_root_kzc);
	else
		printf("no real-root boundary: G(0) = 0 (the plant's zero at s = 0)\n");
	printf("open-loop poles in the right half plane: %d\n\n", dd->p_rhp);
	printf("  region  RHP poles  tested at K, zc           K range               zc range\n");
	size_t stable = 0;
	for (size_t i = 0; i < dd->nrg; i++) {
		const struct tune_dd_region *g = &dd->rg[i];
		char z[16];
		if (g->marginal)
			snprintf(z, sizeof z, "marginal");
		else
			snprintf(z, sizeof z, "%d", g->z_rhp);
		printf("  %6d  %-9s  %-10.4g %-13.4g  %9.4g..%-9.4g  %9.4g..%-9.4g%s\n", g->id, z,
		       g->k_test, g->zc_test, g->k_lo, g->k_hi, g->zc_lo, g->zc_hi,
		       !g->marginal && g->z_rhp == 0 ? "   STABLE" : "");
		stable += !g->marginal && g->z_rhp == 0;
	}
	if (stable)
		printf("\n%zu stabilising region%s (Z = 0)\n", stable, stable == 1 ? "" : "s");
	else
		printf("\nno stabilising region in the window: K (s + zc) cannot stabilise the loop "
		       "there\n");
}

int rt_region(const struct rt_opts *o)
{
	struct rt_ctx c;
	int rc = rt_setup(o, &c);
	if (rc != RT_OK)
		return rc;
	struct tune_design_opts dopt;
	rt_design_opts(o, &c, &dopt);
	const struct tune_dd_opts w = { dopt.k_min, dopt.k_max, dopt.zc_min, dopt.zc_max,
					o->rows ? o->rows : 81 };
	struct tune_dd dd;
	struct tune_design d;
	char err[TUNE_ERR_MAX], csv[1024], locus[1024];
	if (tune_dd_compute(&c.g, &w, &dd, err) < 0) {
		rt_err("region: %s", err);
		return RT_FAIL;
	}
	if (tune_design_run(&c.g, &dopt, &d, err) < 0) {
		rt_err("design search: %s", err);
		tune_dd_free(&dd);
		return RT_FAIL;
	}
	const char *prefix = rt_prefix(o, "region");
	rc = write_csv(prefix, &dd, csv, locus, sizeof csv);
	if (rc != RT_OK) {
		tune_dd_free(&dd);
		return rc;
	}
	const double ck = o->have_k ? o->k : c.rig.k_n_s2_per_rad;
	const double czc = o->have_zc ? o->zc : c.rig.zc_per_s;
	if (!o->no_plot) {
		const struct region_plot p = { csv,       locus, &w,  ck != 0.0,
					       d.found,   ck,    czc, d.k_n_s2_per_rad,
					       d.zc_per_s };
		rc = rt_plot(prefix, region_script, &p);
	}
	if (o->json) {
		struct tune_json j;
		tune_json_begin(&j, stdout);
		tune_json_str(&j, "csv", csv);
		tune_json_str(&j, "locus_csv", locus);
		tune_json_int(&j, "rhp_open_loop_poles", dd.p_rhp);
		tune_json_bool(&j, "real_root_boundary", dd.real_root_boundary);
		tune_json_num(&j, "real_root_kzc_n_s_per_rad", dd.real_root_kzc);
		tune_json_arr(&j, "regions");
		for (size_t i = 0; i < dd.nrg; i++) {
			const struct tune_dd_region *g = &dd.rg[i];
			tune_json_obj(&j, NULL);
			tune_json_int(&j, "id", g->id);
			tune_json_int(&j, "rhp_poles", g->z_rhp);
			tune_json_bool(&j, "marginal", g->marginal);
			tune_json_bool(&j, "stable", !g->marginal && g->z_rhp == 0);
			tune_json_num(&j, "k_test", g->k_test);
			tune_json_num(&j, "zc_test", g->zc_test);
			tune_json_num(&j, "k_lo", g->k_lo);
			tune_json_num(&j, "k_hi", g->k_hi);
			tune_json_num(&j, "zc_lo", g->zc_lo);
			tune_json_num(&j, "zc_hi", g->zc_hi);
			tune_json_obj_end(&j);
		}
		tune_json_arr_end(&j);
		tune_json_bool(&j, "recommended_exists", d.found);
		tune_json_num(&j, "recommended_k_n_s2_per_rad", d.found ? d.k_n_s2_per_rad : NAN);
		tune_json_num(&j, "recommended_zc_per_s", d.found ? d.zc_per_s : NAN);
		tune_json_end(&j);
	} else {
		print_table(&dd, &w);
		if (d.found)
			printf("recommended design K = %.5g, zc = %.5g (region %d)\n",
			       d.k_n_s2_per_rad, d.zc_per_s,
			       tune_dd_region_at(&dd, d.k_n_s2_per_rad, d.zc_per_s));
		printf("wrote %s, %s%s%s%s\n", csv, locus, !o->no_plot && rc == RT_OK ? ", " : "",
		       !o->no_plot && rc == RT_OK ? prefix : "",
		       !o->no_plot && rc == RT_OK ? ".png" : "");
	}
	tune_dd_free(&dd);
	return rc;
}
