/*
 * fit_decay.c - see fit_decay.h: the decay's start and end, and the
 * logarithmic decrement that starts the damped-sine fit (fit_dsine.c).
 * Invariants kept here: only complete half cycles (between two counted
 * crossings) give an extreme; the straight-line fits need at least four
 * of them.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/rigfit/fit_decay.h"

static int line_of(const struct fit_decay_in *in, size_t i)
{
	return in->line ? in->line[i] : (int)i + 1;
}

static int window(const struct fit_decay_in *in, const struct fit_decay_opts *o,
		  struct fit_decay *d, char err[FIT_ERR_MAX])
{
	for (size_t i = 1; i < in->n; i++)
		if (!(in->t_s[i] > in->t_s[i - 1])) {
			snprintf(err, FIT_ERR_MAX,
				 "%s:%d: column t_s: %.9g is not after the previous row's %.9g",
				 in->path, line_of(in, i), in->t_s[i], in->t_s[i - 1]);
			return -1;
		}
	double from = o->from_s, to = isfinite(o->to_s) ? o->to_s : in->t_s[in->n - 1];
	if (!isfinite(from)) {
		from = in->t_s[0];
		if (in->omega1_rad_s) {
			size_t last = in->n; /* last row with the top drive turning */
			for (size_t i = 0; i < in->n; i++)
				if (fabs(in->omega1_rad_s[i]) > o->stopped_rad_s)
					last = i;
			if (last == in->n - 1) {
				snprintf(err, FIT_ERR_MAX, "%s:%d: the top drive is still turning at the "
					 "end (|omega1| %.3g rad/s > %g): no free decay", in->path,
					 line_of(in, last), fabs(in->omega1_rad_s[last]), o->stopped_rad_s);
				return -2;
			}
			if (last < in->n)
				from = in->t_s[last + 1] + o->settle_s;
		}
	}
	size_t i0 = 0, i1 = in->n;
	while (i0 < in->n && in->t_s[i0] < from)
		i0++;
	while (i1 > i0 && in->t_s[i1 - 1] > to)
		i1--;
	if (i1 - i0 < 20) {
		snprintf(err, FIT_ERR_MAX, "%s: %zu rows between %.6g s and %.6g s: too few for a "
			 "decay", in->path, i1 - i0, from, to);
		return -2;
	}
	if (in->wob_n)
		for (size_t i = i0; i < i1; i++)
			if (in->wob_n[i] > o->wob_off_n) {
				snprintf(err, FIT_ERR_MAX, "%s:%d: the bit is on bottom during the decay "
					 "(WOB %.3g N > %g N at %.6g s)", in->path, line_of(in, i),
					 in->wob_n[i], o->wob_off_n, in->t_s[i]);
				return -2;
			}
	d->i0 = i0;
	d->i1 = i1;
	d->t0_s = in->t_s[i0];
	d->t1_s = in->t_s[i1 - 1];
	return 0;
}

/* Least-squares line y = c + m x; returns m. */
static double slope(const double *x, const double *y, size_t n)
{
	double mx = 0, my = 0, sxx = 0, sxy = 0;
	for (size_t i = 0; i < n; i++) {
		mx += x[i] / (double)n;
		my += y[i] / (double)n;
	}
	for (size_t i = 0; i < n; i++) {
		sxx += (x[i] - mx) * (x[i] - mx);
		sxy += (x[i] - mx) * (y[i] - my);
	}
	return sxy / sxx;
}

/* Extreme of |x - c| over rows (a, b), refined by a parabola. */
static void extreme(const struct fit_decay_in *in, size_t a, size_t b, double c, double *t,
		    double *amp)
{
	size_t k = a;
	for (size_t i = a; i < b; i++)
		if (fabs(in->x[i] - c) > fabs(in->x[k] - c))
			k = i;
	*t = in->t_s[k];
	*amp = fabs(in->x[k] - c);
	if (k > a && k + 1 < b) {
		double y0 = fabs(in->x[k - 1] - c), y1 = *amp, y2 = fabs(in->x[k + 1] - c);
		double den = y0 - 2 * y1 + y2;
		if (den < 0) {
			double off = 0.5 * (y0 - y2) / den;
			*amp = y1 - 0.25 * (y0 - y2) * off;
			*t += off * 0.5 * (in->t_s[k + 1] - in->t_s[k - 1]);
		}
	}
}

static int logdec(const struct fit_decay_in *in, struct fit_decay *d, char err[FIT_ERR_MAX])
{
	size_t i0 = d->i0, i1 = d->i1, n = i1 - i0;
	double c = 0, big = 0;
	for (size_t i = i0; i < i1; i++)
		c += in->x[i] / (double)n;
	for (size_t i = i0; i < i1; i++)
		big = fmax(big, fabs(in->x[i] - c));
	double h = 0.05 * big;
	double *tc = malloc(n * sizeof *tc), *ic = malloc(n * sizeof *ic);
	double *tp = malloc(n * sizeof *tp), *lp = malloc(n * sizeof *lp);
	int rc = -2;
	if (!tc || !ic || !tp || !lp) {
		snprintf(err, FIT_ERR_MAX, "out of memory");
		rc = -1;
		goto out;
	}
	size_t m = 0, rows[2] = { 0, 0 };
	int side = 0; /* -1 below -h, +1 above +h */
	for (size_t i = i0; i < i1; i++) {
		double y = in->x[i] - c;
		int s = y > h ? 1 : y < -h ? -1 : 0;
		if (s == 0 || s == side)
			continue;
		if (side != 0) { /* a crossing between the last row on the other side and i */
			size_t j = i;
			while (j > i0 && (in->x[j - 1] - c) * s > 0)
				j--;
			double y0 = in->x[j - 1] - c, y1 = in->x[j] - c;
			tc[m] = in->t_s[j - 1] + (in->t_s[j] - in->t_s[j - 1]) * y0 / (y0 - y1);
			ic[m] = (double)m;
			rows[m % 2] = j;
			if (m >= 1) { /* a complete half cycle between the two crossings */
				double amp;
				extreme(in, rows[(m - 1) % 2], j, c, &tp[m - 1], &amp);
				lp[m - 1] = log(amp);
			}
			m++;
		}
		side = s;
	}
	d->half_cycles = m > 1 ? m - 1 : 0;
	if (d->half_cycles < 4) {
		snprintf(err, FIT_ERR_MAX, "%s: %zu complete half cycles between %.6g s and %.6g s: "
			 "too short or too damped for a decay estimate (at least 4)", in->path,
			 d->half_cycles, d->t0_s, d->t1_s);
		goto out;
	}
	double half = slope(ic, tc, m);
	d->ld_sigma_per_s = -slope(tp, lp, d->half_cycles);
	d->ld_wd_rad_s = M_PI / half;
	d->ld_delta = d->ld_sigma_per_s * 2 * half;
	d->ld_zeta = d->ld_delta / sqrt(4 * M_PI * M_PI + d->ld_delta * d->ld_delta);
	d->ld_wn_rad_s = hypot(d->ld_wd_rad_s, d->ld_sigma_per_s);
	if (!(d->ld_sigma_per_s > 0) || !isfinite(d->ld_wd_rad_s)) {
		snprintf(err, FIT_ERR_MAX, "%s: the oscillation does not decay (sigma %.3g 1/s)",
			 in->path, d->ld_sigma_per_s);
		goto out;
	}
	rc = 0;
out:
	free(tc);
	free(ic);
	free(tp);
	free(lp);
	return rc;
}

int fit_decay(const struct fit_decay_in *in, const struct fit_decay_opts *o, struct fit_decay *d,
	      char err[FIT_ERR_MAX])
{
	memset(d, 0, sizeof *d);
	err[0] = '\0';
	if (in->n < 2) {
		snprintf(err, FIT_ERR_MAX, "%s: %zu data rows: too few", in->path, in->n);
		return -2;
	}
	int rc = window(in, o, d, err);
	if (rc == 0)
		rc = logdec(in, d, err);
	if (rc == 0 && fit_decay_dsine(in, d, err) < 0)
		rc = -2;
	return rc;
}

void fit_decay_c2_from_j2(const struct fit_decay *d, double j2, double *c2, double *se)
{
	*c2 = 2 * j2 * d->sigma_per_s;
	*se = 2 * j2 * d->se_sigma;
}

void fit_decay_c2_from_kt(const struct fit_decay *d, double k_t, double *c2, double *se)
{
	double s = d->sigma_per_s, w = d->wd_rad_s, wn2 = s * s + w * w;
	*c2 = 2 * k_t * s / wn2;
	double g[2] = { 2 * k_t * (w * w - s * s) / (wn2 * wn2), -4 * k_t * s * w / (wn2 * wn2) };
	double v = 0;
	for (int i = 0; i < 2; i++)
		for (int j = 0; j < 2; j++)
			v += g[i] * d->cov_sw[i][j] * g[j];
	*se = sqrt(fmax(0, v));
}
