/*
 * rigtune_freq.c - `rigtune bode` and `rigtune nyquist`: the frequency
 * response of one design, exact (hold and delays) and the paper's Padé-2
 * side by side, as CSV and PNG; and the choice of the design to show.
 *
 * Invariants
 *  - The exact curve is sampled by the same adaptive contour as the
 *    margins (tune_path.h), so its phase is unwrapped without jumps; the
 *    Padé-2 curve is evaluated at the same frequencies.
 *  - CSV columns: bode  w_rad_s,mag_db,phase_deg,mag_db_pade2,phase_deg_pade2
 *                 nyquist w_rad_s,re,im,re_pade2,im_pade2
 */
#include <complex.h>
#include <math.h>
#include <stdio.h>

#include "tools/rigtune/rigtune_cli.h"
#include "tools/rigtune/tune_path.h"
#include "tools/rigtune/tune_plot.h"

int rt_pick_design(const struct rt_opts *o, const struct rt_ctx *c, double *k, double *zc,
		   const char **source)
{
	*k = o->have_k ? o->k : c->rig.k_n_s2_per_rad;
	*zc = o->have_zc ? o->zc : c->rig.zc_per_s;
	*source = o->have_k || o->have_zc ? "--k/--zc" : "configured";
	if (*k != 0.0)
		return RT_OK;
	struct tune_design_opts dopt;
	struct tune_design d;
	char err[TUNE_ERR_MAX];
	rt_design_opts(o, c, &dopt);
	if (tune_design_run(&c->g, &dopt, &d, err) < 0) {
		rt_err("design search: %s", err);
		return RT_FAIL;
	}
	if (!d.found) {
		rt_err("K = 0 (no feedback) and no recommended design exists: give --k and --zc");
		return RT_FAIL;
	}
	*k = d.k_n_s2_per_rad;
	*zc = d.zc_per_s;
	*source = "recommended";
	return RT_OK;
}

struct freq_plot {
	const char *csv;
	double k, zc;
	bool nyquist;
	double radius; /* Nyquist axes half-width */
};

static void bode_script(FILE *f, const char *png, const void *arg)
{
	const struct freq_plot *p = arg;
	tune_plot_preamble(f, png, 900, 750);
	fprintf(f,
		"set multiplot layout 2,1 title 'Loop L(jω) = K (jω + z_c) G(jω), K = %.4g "
		"N·s²/rad, z_c = %.4g 1/s'\n",
		p->k, p->zc);
	fprintf(f, "set logscale x\nset format x '10^{%%L}'\n");
	fprintf(f, "set ylabel 'magnitude (dB)'\n");
	fprintf(f,
		"plot '%s' using 1:2 skip 1 with lines lw 2 title 'exact delays', "
		"'' using 1:4 skip 1 with lines dt 2 lw 2 title 'Padé-2 (paper)', "
		"0 with lines lc 'black' notitle\n",
		p->csv);
	fprintf(f, "set xlabel 'frequency ω (rad/s)'\nset ylabel 'phase (deg)'\n");
	fprintf(f,
		"plot '%s' using 1:3 skip 1 with lines lw 2 title 'exact delays', "
		"'' using 1:5 skip 1 with lines dt 2 lw 2 title 'Padé-2 (paper)', "
		"-180 with lines lc 'black' notitle\n",
		p->csv);
	fprintf(f, "unset multiplot\n");
}

static void nyquist_script(FILE *f, const char *png, const void *arg)
{
	const struct freq_plot *p = arg;
	tune_plot_preamble(f, png, 800, 750);
	fprintf(f,
		"set title 'Nyquist: L(jω), K = %.4g N·s²/rad, z_c = %.4g 1/s "
		"(dotted: ω < 0)'\n",
		p->k, p->zc);
	fprintf(f, "set size ratio -1\nset xrange [%g:%g]\nset yrange [%g:%g]\n", -p->radius,
		p->radius, -p->radius, p->radius);
	fprintf(f, "set xlabel 'Re L (dimensionless)'\nset ylabel 'Im L (dimensionless)'\n");
	fprintf(f,
		"plot '%s' using 2:3 skip 1 with lines lw 2 lc 1 title 'exact delays', "
		"'' using 2:(-$3) skip 1 with lines dt 3 lc 1 notitle, "
		"'' using 4:5 skip 1 with lines dt 2 lw 2 lc 2 title 'Padé-2 (paper)', "
		"'' using 4:(-$5) skip 1 with lines dt 3 lc 2 notitle, "
		"'+' using (-1):(0) every ::0::0 with points pt 7 ps 1.5 lc 'red' "
		"title 'critical point -1'\n",
		p->csv);
}

static int run(const struct rt_opts *o, bool nyquist)
{
	const char *verb = nyquist ? "nyquist" : "bode";
	struct rt_ctx c;
	int rc = rt_setup(o, &c);
	if (rc != RT_OK)
		return rc;
	double k, zc;
	const char *source;
	if ((rc = rt_pick_design(o, &c, &k, &zc, &source)) != RT_OK)
		return rc;
	struct tune_tf l, l2;
	char err[TUNE_ERR_MAX], csv[1024];
	if (tune_kc_apply(&c.g, k, zc, &l) < 0 || tune_tf_pade2(&l, &l2) < 0) {
		rt_err("loop degree overflow");
		return RT_FAIL;
	}
	const double wlo = o->w_range.set ? o->w_range.lo : 0.02 * c.rig.lin.wn_rad_s;
	const double whi = o->w_range.set ? o->w_range.hi : 20.0 * c.rig.lin.wn_rad_s;
	if (!(wlo > 0.0)) {
		rt_err("%s: --w-range: frequencies must be positive", verb);
		return RT_USAGE;
	}
	struct tune_path_opts po = tune_path_defaults();
	po.per_decade = 200;
	po.has_target = true;
	po.target = -1.0;
	struct tune_path path;
	if (tune_path_build(&l, &po, &path, err) < 0) {
		rt_err("%s", err);
		return RT_FAIL;
	}
	const char *prefix = rt_prefix(o, verb);
	FILE *f = rt_open(prefix, ".csv", csv, sizeof csv);
	if (!f) {
		tune_path_free(&path);
		return RT_FAIL;
	}
	fprintf(f, nyquist ? "w_rad_s,re,im,re_pade2,im_pade2\n"
			   : "w_rad_s,mag_db,phase_deg,mag_db_pade2,phase_deg_pade2\n");
	double complex prev = 0.0, prev2 = 0.0;
	double ph = 0.0, ph2 = 0.0, rmax = 0.0;
	bool first = true;
	size_t rows = 0;
	for (size_t i = 0; i < path.n; i++) {
		const struct tune_path_pt *p = &path.pt[i];
		if (!p->on_axis || p->w_rad_s <= 0.0 || cabs(p->L) == 0.0)
			continue;
		const double complex e = p->L, a = tune_tf_eval_jw(&l2, p->w_rad_s);
		/* unwrap from the first sample, whatever the range */
		ph = first ? carg(e) : ph + carg(e / prev);
		ph2 = first ? carg(a) : ph2 + carg(a / prev2);
		prev = e;
		prev2 = a;
		first = false;
		if (p->w_rad_s < wlo || p->w_rad_s > whi)
			continue;
		rmax = fmax(rmax, fmax(cabs(e), cabs(a)));
		if (nyquist)
			fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g\n", p->w_rad_s, creal(e), cimag(e),
				creal(a), cimag(a));
		else
			fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g\n", p->w_rad_s, 20.0 * log10(cabs(e)),
				ph * 180.0 / M_PI, 20.0 * log10(cabs(a)), ph2 * 180.0 / M_PI);
		rows++;
	}
	tune_path_free(&path);
	if (rt_close(f, csv) != RT_OK)
		return RT_FAIL;
	struct rt_design_report *r;
	if ((rc = rt_design_analyse(&c, k, zc, &r)) != RT_OK)
		return rc;
	int plot_rc = RT_OK;
	if (!o->no_plot) {
		const struct freq_plot fp = { csv, k, zc, nyquist,
					      fmin(5.0, fmax(1.5, 1.1 * rmax)) };
		plot_rc = rt_plot(prefix, nyquist ? nyquist_script : bode_script, &fp);
	}
	if (o->json) {
		struct tune_json j;
		tune_json_begin(&j, stdout);
		tune_json_str(&j, "design_source", source);
		tune_json_str(&j, "csv", csv);
		tune_json_int(&j, "rows", (long)rows);
		tune_json_bool(&j, "plot", !o->no_plot && plot_rc == RT_OK);
		rt_design_json(&j, "design", r);
		tune_json_end(&j);
	} else {
		printf("%s: %zu frequencies from %.4g to %.4g rad/s in %s", verb, rows, wlo, whi,
		       csv);
		if (!o->no_plot && plot_rc == RT_OK)
			printf(" and %s.png", prefix);
		printf("\n");
		rt_design_print(r, source[0] == 'r' ? "Recommended design" : "Design");
	}
	rt_design_free(r);
	return plot_rc;
}

int rt_bode(const struct rt_opts *o)
{
	return run(o, false);
}

int rt_nyquist(const struct rt_opts *o)
{
	return run(o, true);
}
