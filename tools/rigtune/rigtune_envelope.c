/*
 * rigtune_envelope.c - `rigtune envelope`: the stick-slip envelope over a
 * WOB x RPM grid (tune_envelope.h) as CSV, PNG map and text.
 *
 * Invariants
 *  - CSV columns: PREFIX.csv  wob_n,rpm,growth_rate_per_s,zeta,stable,cl_abscissa_per_s
 *                 PREFIX-boundary.csv  wob_n,rpm_boundary
 *    (cl_abscissa_per_s empty unless --closed; a row without a boundary
 *    inside the RPM range is left out of the boundary file).
 *  - The map colours the open-loop growth rate (or, with --closed, the
 *    closed-loop abscissa), red unstable, blue stable, 0 white.
 */
#include <math.h>
#include <stdio.h>

#include "tools/rigtune/rigtune_cli.h"
#include "tools/rigtune/tune_envelope.h"
#include "tools/rigtune/tune_plot.h"

struct env_plot {
	const char *csv, *boundary;
	bool closed;
	double wob_n, rpm; /* operating point marker */
	double cmax;       /* colour range half-width */
};

static void envelope_script(FILE *f, const char *png, const void *arg)
{
	const struct env_plot *p = arg;
	tune_plot_preamble(f, png, 1000, 700);
	fprintf(f, "set title '%s'\n",
		p->closed ? "Closed-loop envelope: largest real part of the poles (1/s)"
			  : "Stick-slip envelope: growth rate of the torsional mode (1/s)");
	fprintf(f, "set xlabel 'bit speed (RPM)'\nset ylabel 'weight on bit (N)'\n");
	fprintf(f, "set cblabel '%s (1/s)'\n", p->closed ? "closed-loop abscissa" : "growth rate");
	fprintf(f, "set palette defined (-1 '#2166ac', 0 'white', 1 '#b2182b')\n");
	/* a third of the largest |rate|: small rates near the boundary still show */
	fprintf(f, "set cbrange [%g:%g]\nunset grid\nset autoscale fix\n", -p->cmax / 3.0,
		p->cmax / 3.0);
	fprintf(f,
		"plot '%s' using 2:1:%d skip 1 with image notitle, "
		"'%s' using 2:1 skip 1 with linespoints lw 2 lc 'black' "
		"title 'open-loop boundary (a2_{SI} + c_2 = 0)', "
		"'+' using (%g):(%g) every ::0::0 with points pt 7 ps 1.5 lc 'black' "
		"title 'operating point'\n",
		p->csv, p->closed ? 6 : 3, p->boundary, p->rpm, p->wob_n);
}

static void defaults(const struct rt_opts *o, struct tune_envelope_opts *e)
{
	*e = (struct tune_envelope_opts){ 10.0, 100.0, 10, 50.0, 600.0, 12, false, 0.0, 0.0 };
	if (o->wob_range.set) {
		e->wob_min_n = o->wob_range.lo;
		e->wob_max_n = o->wob_range.hi;
		if (o->wob_range.n)
			e->wob_steps = o->wob_range.n;
	}
	if (o->rpm_range.set) {
		e->rpm_min = o->rpm_range.lo;
		e->rpm_max = o->rpm_range.hi;
		if (o->rpm_range.n)
			e->rpm_steps = o->rpm_range.n;
	}
}

static int write_csv(const char *prefix, const struct tune_envelope *env, bool closed, char *csv,
		     char *bnd, size_t n, double *cmax)
{
	FILE *f = rt_open(prefix, ".csv", csv, n);
	if (!f)
		return RT_FAIL;
	fprintf(f, "wob_n,rpm,growth_rate_per_s,zeta,stable,cl_abscissa_per_s\n");
	*cmax = 0.0;
	for (int i = 0; i < env->nw * env->nr; i++) {
		const struct tune_envelope_pt *p = &env->pt[i];
		fprintf(f, "%.9g,%.9g,%.9g,%.9g,%d,", p->wob_n, p->rpm, p->sigma_s, p->zeta,
			p->stable);
		if (closed)
			fprintf(f, "%.9g", p->cl_sigma_s);
		fprintf(f, "\n");
		const double v = closed ? p->cl_sigma_s : p->sigma_s;
		if (isfinite(v))
			*cmax = fmax(*cmax, fabs(v));
	}
	if (rt_close(f, csv) != RT_OK)
		return RT_FAIL;
	f = rt_open(prefix, "-boundary.csv", bnd, n);
	if (!f)
		return RT_FAIL;
	fprintf(f, "wob_n,rpm_boundary\n");
	for (int i = 0; i < env->nw; i++)
		if (isfinite(env->boundary_rpm[i]))
			fprintf(f, "%.9g,%.9g\n", env->pt[i * env->nr].wob_n, env->boundary_rpm[i]);
	return rt_close(f, bnd);
}

static void print_map(const struct tune_envelope *env, bool closed)
{
	printf("%s (u: unstable, s: stable; growth rate in 1/s)\n",
	       closed ? "Closed-loop envelope" : "Stick-slip envelope, open loop");
	printf("  WOB \\ RPM");
	for (int j = 0; j < env->nr; j++)
		printf(" %8.4g", env->pt[j].rpm);
	printf("   open-loop boundary RPM\n");
	for (int i = 0; i < env->nw; i++) {
		printf("  %7.4g N", env->pt[i * env->nr].wob_n);
		for (int j = 0; j < env->nr; j++) {
			const struct tune_envelope_pt *p = &env->pt[i * env->nr + j];
			printf(" %c%+7.3f", p->stable ? 's' : 'u',
			       closed ? p->cl_sigma_s : p->sigma_s);
		}
		if (isfinite(env->boundary_rpm[i]))
			printf("   %.4g\n", env->boundary_rpm[i]);
		else
			printf("   none in range\n");
	}
}

int rt_envelope(const struct rt_opts *o)
{
	struct rt_ctx c;
	int rc = rt_setup(o, &c);
	if (rc != RT_OK)
		return rc;
	struct tune_envelope_opts e;
	defaults(o, &e);
	if (!(e.wob_min_n > 0.0) || !(e.rpm_min > 0.0)) {
		rt_err("envelope: the grid needs WOB > 0 (on bottom) and RPM > 0");
		return RT_USAGE;
	}
	if (o->closed) {
		const char *source;
		e.closed = true;
		if ((rc = rt_pick_design(o, &c, &e.k_n_s2_per_rad, &e.zc_per_s, &source)) != RT_OK)
			return rc;
		if (!o->json)
			printf("design (%s): K = %.5g N·s²/rad, zc = %.5g 1/s\n", source,
			       e.k_n_s2_per_rad, e.zc_per_s);
	}
	struct tune_envelope env;
	char err[TUNE_ERR_MAX], csv[1024], bnd[1024];
	if (tune_envelope_compute(&c.rig, &c.cfg.plant, &e, &env, err) < 0) {
		rt_err("envelope: %s", err);
		return RT_FAIL;
	}
	const char *prefix = rt_prefix(o, "envelope");
	double cmax;
	rc = write_csv(prefix, &env, e.closed, csv, bnd, sizeof csv, &cmax);
	if (rc != RT_OK) {
		tune_envelope_free(&env);
		return rc;
	}
	if (!o->no_plot) {
		const struct env_plot p = { csv,           bnd,
					    e.closed,      c.rig.lin.wob_n,
					    c.rig.lin.rpm, cmax > 0.0 ? cmax : 1.0 };
		rc = rt_plot(prefix, envelope_script, &p);
	}
	if (o->json) {
		struct tune_json j;
		tune_json_begin(&j, stdout);
		tune_json_str(&j, "csv", csv);
		tune_json_str(&j, "boundary_csv", bnd);
		tune_json_bool(&j, "closed", e.closed);
		tune_json_arr(&j, "boundary");
		for (int i = 0; i < env.nw; i++) {
			tune_json_obj(&j, NULL);
			tune_json_num(&j, "wob_n", env.pt[i * env.nr].wob_n);
			tune_json_num(&j, "rpm_boundary", env.boundary_rpm[i]);
			tune_json_obj_end(&j);
		}
		tune_json_arr_end(&j);
		tune_json_end(&j);
	} else {
		print_map(&env, e.closed);
		printf("wrote %s, %s", csv, bnd);
		if (!o->no_plot && rc == RT_OK)
			printf(", %s.png", prefix);
		printf("\n");
	}
	tune_envelope_free(&env);
	return rc;
}
