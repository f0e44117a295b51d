/*
 * fit_report.c - see fit_report.h. Invariant kept here: the kept plateaus
 * and the fit points are walked in the same order (the i-th kept plateau
 * is point i).
 */
#include <math.h>
#include <stdio.h>

#include "tools/rigfit/fit_cli.h"
#include "tools/rigfit/fit_map.h"
#include "tools/rigfit/fit_plot.h"
#include "tools/rigfit/fit_report.h"

static const char *const pname[FIT_NP] = { "mu", "a", "b", "rpm0" };
static const char *const punit[FIT_NP] = { "N·m/(N^a·RPM^b)", "", "", "RPM" };

static size_t nkept(const struct fit_law_report *R)
{
	size_t k = 0;
	for (size_t i = 0; i < R->np; i++)
		k += R->p[i].kept;
	return k;
}

void fit_report_law_ini(FILE *f, const struct fit_law_report *R)
{
	const struct fit_law_result *r = R->r;
	fprintf(f, "[rock]\n; fitted by rigfit from %s: %zu plateaus, R² %.8f\n", R->source, r->n,
		r->r2);
	fprintf(f, "mu = %.6g\na = %.6g\nb = %.6g\n", r->p[FIT_MU], r->p[FIT_A], r->p[FIT_B]);
	if (R->o->fit_rpm0)
		fprintf(f, "rpm0 = %.6g\n", r->p[FIT_RPM0]);
}

static void dropped_text(FILE *f, const struct fit_law_report *R)
{
	for (size_t i = 0; i < R->np; i++) {
		const struct fit_plateau *q = &R->p[i];
		if (q->kept)
			continue;
		if (R->recording)
			fprintf(f, "  dropped %9.3f-%9.3f s: %s\n", q->t_begin_s, q->t_end_s, q->why);
		else
			fprintf(f, "  dropped plateau %d (line %d): %s\n", q->id, q->line, q->why);
	}
}

static void kept_text(FILE *f, const struct fit_law_report *R)
{
	fprintf(f, "\n%s %8s %8s %10s %10s %11s %10s\n",
		R->recording ? "     from_s     to_s" : "plateau  line", "wob_n", "rpm", "tob_nm",
		"fit_nm", "resid_nm", "sigma_nm");
	size_t k = 0;
	for (size_t i = 0; i < R->np; i++) {
		const struct fit_plateau *q = &R->p[i];
		if (!q->kept)
			continue;
		const struct fit_law_point *pt = &R->pt[k];
		if (R->recording)
			fprintf(f, "%9.3f %9.3f", q->t_begin_s, q->t_end_s);
		else
			fprintf(f, "%7d %5d", q->id, q->line);
		fprintf(f, " %8.3f %8.2f %10.6f %10.6f %11.3e %10.3e\n", pt->wob_n, pt->rpm,
			pt->tob_nm, R->fitted_nm[k], pt->tob_nm - R->fitted_nm[k],
			R->weighted ? pt->sigma_nm : NAN);
		k++;
	}
}

void fit_report_law_text(FILE *f, const struct fit_law_report *R)
{
	const struct fit_law_result *r = R->r;
	const struct fit_law_opts *o = R->o;
	fprintf(f, "rigfit: %s from %s (%s)\n",
		R->recording ? "plateaus found in the recording" : "plateau table", R->source,
		R->columns);
	fprintf(f, "%zu %s, %zu kept, %zu dropped\n", R->np, R->recording ? "stretches" : "plateaus",
		nkept(R), R->np - nkept(R));
	if (!R->recording) {
		fprintf(f, "steadiness: bit speed std <= %g%% of its mean over each plateau "
			"(--speed-tol); %zu dropped as unsteady", 100 * R->screen->speed_tol,
			R->unsteady);
		if (R->unjudged)
			fprintf(f, ", %zu kept unjudged (no omega2_std_rad_s)", R->unjudged);
		if (*R->coupling)
			fprintf(f, "\ncoupling: %s (plant.coupling in the table's header)\n",
				R->coupling);
		else
			fprintf(f, "\ncoupling: not recorded in the table\n");
	}
	dropped_text(f, R);
	fprintf(f, "\nlaw: tau = mu F^a RPM^b s(RPM), F in N, RPM of the bit, tau in N·m\n");
	if (o->rpm0_rpm > 0)
		fprintf(f, "smoothing: s = 1 - exp(-RPM/RPM0), RPM0 %s %g RPM (%s); smallest s over "
			"the kept plateaus %.6f\n", o->fit_rpm0 ? "fitted, started at" : "=",
			o->rpm0_rpm, R->rpm0_from, r->smooth_min);
	else
		fprintf(f, "smoothing: none (s = 1)\n");
	if (R->weighted)
		fprintf(f, "weights: 1/sigma^2, sigma = tob_std/sqrt(n) (standard error of each "
			"plateau's mean TOB, floored at 0.1 x the median)\n");
	else
		fprintf(f, "weights: none (%s)\n", R->why_unweighted);
	fprintf(f, "start (log-linear OLS): mu %.6g, a %.6g, b %.6g\n", r->start[FIT_MU],
		r->start[FIT_A], r->start[FIT_B]);
	fprintf(f, "fit: nonlinear least squares (GSL, Levenberg-Marquardt trust region), %zu "
		"iterations, stopped on %s\n\n", r->iterations, r->stop);
	fprintf(f, "%-5s %13s %12s   %-29s %s\n", "param", "estimate", "std err", "95% interval",
		R->have_config ? "configuration" : "");
	for (size_t k = 0; k < r->np; k++) {
		fprintf(f, "%-5s %13.6g %12.3g   [%12.6g, %12.6g]", pname[k], r->p[k], r->se[k],
			r->lo[k], r->hi[k]);
		if (R->have_config)
			fprintf(f, "  %g (fit %+.3f%%, %s)", R->config[k],
				100 * (r->p[k] / R->config[k] - 1),
				R->config[k] >= r->lo[k] && R->config[k] <= r->hi[k] ? "inside"
										      : "outside");
		fprintf(f, "%s%s\n", *punit[k] ? "  " : "", punit[k]);
	}
	fprintf(f, "\nR² %.8f   RMS residual %.3e N·m   chi²/dof %.4g   dof %zu   t(0.975, %zu) "
		"%.4f\n", r->r2, r->rms_nm, r->chi2_dof, r->dof, r->dof, r->t975);
	fprintf(f, "(standard errors from the Jacobian at the solution, scaled by the residual "
		"variance)\n");
	kept_text(f, R);
	fprintf(f, "\nINI snippet to paste (%s):\n", R->have_config ? R->config_path : "config/sim.ini");
	fit_report_law_ini(f, R);
}

static void param_json(FILE *f, const struct fit_law_report *R, size_t k)
{
	const struct fit_law_result *r = R->r;
	fprintf(f, "    \"%s\": {\"value\": ", pname[k]);
	fit_json_num(f, r->p[k]);
	fputs(", \"se\": ", f);
	fit_json_num(f, k < r->np ? r->se[k] : 0);
	fputs(", \"ci95\": [", f);
	fit_json_num(f, r->lo[k]);
	fputs(", ", f);
	fit_json_num(f, r->hi[k]);
	fprintf(f, "], \"fitted\": %s, \"start\": ", k < r->np ? "true" : "false");
	fit_json_num(f, r->start[k]);
	if (R->have_config) {
		fputs(", \"config\": ", f);
		fit_json_num(f, R->config[k]);
	}
	fputs("}", f);
}

void fit_report_law_json(FILE *f, const struct fit_law_report *R)
{
	const struct fit_law_result *r = R->r;
	fputs("{\n  \"source\": ", f);
	fit_json_str(f, R->source);
	fprintf(f, ",\n  \"recording\": %s,\n  \"plateaus\": [\n", R->recording ? "true" : "false");
	size_t k = 0;
	for (size_t i = 0; i < R->np; i++) {
		const struct fit_plateau *q = &R->p[i];
		fprintf(f, "    {\"id\": %d, \"line\": %d, \"t_begin_s\": ", q->id, q->line);
		fit_json_num(f, q->t_begin_s);
		fputs(", \"t_end_s\": ", f);
		fit_json_num(f, q->t_end_s);
		fputs(", \"wob_n\": ", f);
		fit_json_num(f, q->wob_n);
		fputs(", \"rpm\": ", f);
		fit_json_num(f, q->omega2_rad_s / FIT_RAD_S_PER_RPM);
		fputs(", \"tob_nm\": ", f);
		fit_json_num(f, q->tob_nm);
		fprintf(f, ", \"kept\": %s", q->kept ? "true" : "false");
		if (q->kept) {
			fputs(", \"fit_nm\": ", f);
			fit_json_num(f, R->fitted_nm[k]);
			fputs(", \"sigma_nm\": ", f);
			fit_json_num(f, R->weighted ? R->pt[k].sigma_nm : NAN);
			k++;
		} else {
			fputs(", \"why\": ", f);
			fit_json_str(f, q->why);
		}
		fprintf(f, "}%s\n", i + 1 < R->np ? "," : "");
	}
	fprintf(f, "  ],\n  \"plateaus_kept\": %zu,\n  \"plateaus_dropped\": %zu,\n", r->n,
		R->np - r->n);
	if (!R->recording) {
		fprintf(f, "  \"plateaus_unsteady\": %zu,\n  \"plateaus_unjudged\": %zu,\n"
			"  \"speed_tol\": ", R->unsteady, R->unjudged);
		fit_json_num(f, R->screen->speed_tol);
		fputs(",\n  \"coupling\": ", f);
		if (*R->coupling)
			fit_json_str(f, R->coupling);
		else
			fputs("null", f);
		fputs(",\n", f);
	}
	fprintf(f, "  \"weighted\": %s,\n  \"params\": {\n", R->weighted ? "true" : "false");
	for (size_t p = 0; p < FIT_NP; p++) {
		param_json(f, R, p);
		fputs(p + 1 < FIT_NP ? ",\n" : "\n", f);
	}
	fputs("  },\n  \"r2\": ", f);
	fit_json_num(f, r->r2);
	fputs(",\n  \"rms_nm\": ", f);
	fit_json_num(f, r->rms_nm);
	fputs(",\n  \"chi2_dof\": ", f);
	fit_json_num(f, r->chi2_dof);
	fprintf(f, ",\n  \"dof\": %zu,\n  \"t975\": ", r->dof);
	fit_json_num(f, r->t975);
	fputs(",\n  \"smooth_min\": ", f);
	fit_json_num(f, r->smooth_min);
	fprintf(f, ",\n  \"iterations\": %zu,\n  \"ini\": ", r->iterations);
	char ini[512];
	snprintf(ini, sizeof ini, "[rock]\nmu = %.6g\na = %.6g\nb = %.6g\n", r->p[FIT_MU],
		 r->p[FIT_A], r->p[FIT_B]);
	fit_json_str(f, ini);
	fputs("\n}\n", f);
}

int fit_report_law_plot(const char *png, const struct fit_law_report *R, char err[FIT_ERR_MAX])
{
	struct fit_plot P;
	if (fit_plot_begin(&P, png, 1000, 800, err) < 0)
		return -1;
	FILE *f = P.f;
	fputs("$d << EOD\n", f);
	for (size_t i = 0; i < R->npts; i++)
		fprintf(f, "%.9g %.9g %.9g %.9g\n", R->pt[i].rpm, R->pt[i].wob_n,
			1e3 * (R->pt[i].tob_nm - R->fitted_nm[i]), 1e3 * R->pt[i].tob_nm);
	fputs("EOD\n", f);
	const struct fit_law_result *r = R->r;
	fprintf(f, "set multiplot layout 2,1 title 'rock-bit law fit: mu = %.5g, a = %.4g, "
		"b = %.4g   (R² %.6f, RMS %.3g mN·m, %zu plateaus)'\n", r->p[FIT_MU], r->p[FIT_A],
		r->p[FIT_B], r->r2, 1e3 * r->rms_nm, r->n);
	fputs("set xzeroaxis lt -1\nset cblabel 'WOB (N)'\nset palette rgb 33,13,10\n"
	      "set xlabel 'bit speed (RPM)'\nset ylabel 'TOB residual, measured - fit (mN·m)'\n"
	      "plot $d using 1:3:2 with points pt 7 ps 1.2 palette notitle\n"
	      "set xlabel 'WOB (N)'\nset cblabel 'bit speed (RPM)'\n"
	      "plot $d using 2:3:1 with points pt 7 ps 1.2 palette notitle\n"
	      "unset multiplot\n",
	      f);
	return fit_plot_run(&P, err);
}
