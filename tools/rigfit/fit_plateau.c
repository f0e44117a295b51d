/*
 * fit_plateau.c - see fit_plateau.h. Invariant kept here: a plateau is
 * dropped by the first rule it breaks, and its reason names the rule, the
 * value and the threshold.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/rigfit/fit_map.h"
#include "tools/rigfit/fit_plateau.h"

static double at(const double *col, size_t i, double dflt)
{
	return col && isfinite(col[i]) ? col[i] : dflt;
}

int fit_plateaus_from_table(const struct fit_plateau_cols *c, const int *line, size_t n,
			    struct fit_plateau **out)
{
	*out = calloc(n ? n : 1, sizeof **out);
	if (!*out)
		return -1;
	for (size_t i = 0; i < n; i++) {
		struct fit_plateau *p = &(*out)[i];
		p->id = (int)at(c->plateau, i, (double)i);
		p->line = line ? line[i] : 0;
		p->t_begin_s = p->t_end_s = NAN;
		p->wob_n = at(c->wob, i, NAN);
		p->omega2_rad_s = at(c->omega2, i, NAN);
		p->tob_nm = at(c->tob, i, NAN);
		p->tob_std_nm = at(c->tob_std, i, NAN);
		/* an infinite std is a spread (unsteady); a negative one, or one
		 * of fewer than 2 samples (the writers put 0 there), is none known */
		p->omega2_std_rad_s = c->omega2_std && c->omega2_std[i] >= 0 ? c->omega2_std[i] : NAN;
		if (at(c->n_omega2, i, 2) < 2)
			p->omega2_std_rad_s = NAN;
		p->wob_std_n = at(c->wob_std, i, NAN);
		p->n = at(c->n_load, i, 0);
		p->complete = at(c->complete, i, 1) != 0;
		p->kept = true;
	}
	return 0;
}

double fit_speed_rel_std(double mean_rad_s, double std_rad_s)
{
	return std_rad_s / fmax(fabs(mean_rad_s), FIT_RPM_MIN * FIT_RAD_S_PER_RPM);
}

void fit_unsteady_why(char *out, size_t n, double rel, double tol, bool up_to)
{
	snprintf(out, n, "unsteady: bit speed std %s%.3g%% of its mean (> %.3g%%)",
		 up_to ? "up to " : "", 100 * rel, 100 * tol);
}

size_t fit_plateaus_screen(struct fit_plateau *p, size_t n, const struct fit_screen_opts *o)
{
	size_t kept = 0;
	for (size_t i = 0; i < n; i++) {
		struct fit_plateau *q = &p[i];
		if (!q->kept)
			continue;
		double rpm = q->omega2_rad_s / FIT_RAD_S_PER_RPM;
		double rel = fit_speed_rel_std(q->omega2_rad_s, q->omega2_std_rad_s);
		bool judged = o->speed_tol > 0 && !isnan(rel); /* an infinite std is unsteady */
		q->kept = q->unsteady = q->unjudged = false;
		if (!q->complete)
			snprintf(q->why, sizeof q->why,
				 "incomplete (left before its full recording time)");
		else if (!isfinite(q->wob_n) || !isfinite(rpm) || !isfinite(q->tob_nm))
			snprintf(q->why, sizeof q->why, "a mean is missing");
		else if (q->wob_n <= o->wob_min_n)
			snprintf(q->why, sizeof q->why, "off bottom (WOB %.3g N <= %g N)", q->wob_n,
				 o->wob_min_n);
		else if (fabs(rpm) < o->rpm_min)
			snprintf(q->why, sizeof q->why, "near zero speed (%.3g RPM < %g RPM)", rpm,
				 o->rpm_min);
		else if (judged && rel > o->speed_tol) {
			fit_unsteady_why(q->why, sizeof q->why, rel, o->speed_tol, false);
			q->unsteady = true;
		} else if (q->tob_nm * rpm <= 0)
			snprintf(q->why, sizeof q->why,
				 "TOB %.4g N·m not of the sign of the speed %.4g RPM", q->tob_nm, rpm);
		else
			q->kept = true;
		q->unjudged = q->kept && o->speed_tol > 0 && !judged;
		kept += q->kept;
	}
	return kept;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

size_t fit_plateaus_points(const struct fit_plateau *p, size_t n, struct fit_law_point *pt,
			   bool *weighted, const char **why)
{
	size_t m = 0;
	*weighted = true;
	*why = "";
	for (size_t i = 0; i < n; i++) {
		if (!p[i].kept)
			continue;
		double sgn = p[i].omega2_rad_s < 0 ? -1 : 1; /* the law is odd in speed */
		double sigma = p[i].n > 0 ? p[i].tob_std_nm / sqrt(p[i].n) : NAN;
		if (!(sigma > 0)) {
			*weighted = false;
			*why = p[i].n > 0 ? "a plateau has no positive TOB standard deviation"
					  : "a plateau has no sample count (n_load)";
		}
		pt[m++] = (struct fit_law_point){ .wob_n = p[i].wob_n,
						  .rpm = sgn * p[i].omega2_rad_s / FIT_RAD_S_PER_RPM,
						  .tob_nm = sgn * p[i].tob_nm,
						  .sigma_nm = sigma };
	}
	if (!*weighted || m == 0) {
		for (size_t i = 0; i < m; i++)
			pt[i].sigma_nm = 1;
		return m;
	}
	double *s = malloc(m * sizeof *s);
	if (!s) { /* fall back to an unweighted fit rather than fail */
		*weighted = false;
		*why = "out of memory for the weights";
		return m;
	}
	for (size_t i = 0; i < m; i++)
		s[i] = pt[i].sigma_nm;
	qsort(s, m, sizeof *s, cmp_double);
	double median = m % 2 ? s[m / 2] : 0.5 * (s[m / 2 - 1] + s[m / 2]);
	free(s);
	for (size_t i = 0; i < m; i++)
		if (pt[i].sigma_nm < 0.1 * median)
			pt[i].sigma_nm = 0.1 * median;
	return m;
}
