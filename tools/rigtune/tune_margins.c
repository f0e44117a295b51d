/*
 * tune_margins.c - crossover search and margins (tune_margins.h).
 *
 * Invariants
 *  - Brackets come only from consecutive on-axis samples (never across an
 *    indentation arc), so every bracket is an interval of real frequency.
 *  - The refined functions are ln|L(j w)| (gain crossovers) and
 *    Im L / |L| = sin(arg L) (real-axis crossings), both smooth where L is
 *    finite and non-zero; GSL's abort-on-error handler is off during the
 *    solve and restored after it.
 */
#include <math.h>
#include <stdio.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "tools/rigtune/tune_margins.h"

enum fn_kind { FN_LOGMAG, FN_SINARG };

struct fn_ctx {
	const struct tune_tf *tf;
	enum fn_kind kind;
};

static double fn_eval(double w, void *arg)
{
	const struct fn_ctx *c = arg;
	const double complex l = tune_tf_eval_jw(c->tf, w);
	if (c->kind == FN_LOGMAG)
		return log(cabs(l));
	return cimag(l) / cabs(l);
}

static double fn_at(const struct tune_path_pt *p, enum fn_kind kind)
{
	return kind == FN_LOGMAG ? log(cabs(p->L)) : cimag(p->L) / cabs(p->L);
}

/* Root of the function in [a, b] (f(a) f(b) < 0). NAN on failure. */
static double brent(const struct tune_tf *tf, enum fn_kind kind, double a, double b)
{
	struct fn_ctx ctx = { tf, kind };
	gsl_function f = { .function = fn_eval, .params = &ctx };
	gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
	if (!s)
		return NAN;
	gsl_error_handler_t *old = gsl_set_error_handler_off();
	double r = NAN;
	if (gsl_root_fsolver_set(s, &f, a, b) == GSL_SUCCESS) {
		for (int it = 0; it < 200; it++) {
			if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS)
				break;
			const double lo = gsl_root_fsolver_x_lower(s),
				     hi = gsl_root_fsolver_x_upper(s);
			r = gsl_root_fsolver_root(s);
			if (gsl_root_test_interval(lo, hi, 0.0, 1e-13) == GSL_SUCCESS)
				break;
		}
	}
	gsl_set_error_handler(old);
	gsl_root_fsolver_free(s);
	return r;
}

static bool usable(const struct tune_path_pt *p)
{
	const double m = cabs(p->L);
	return p->on_axis && m > 0.0 && isfinite(m);
}

int tune_real_crossings(const struct tune_tf *tf, const struct tune_path *path, double gain_max,
			struct tune_real_crossing *out, int max, bool *truncated)
{
	const double gmax = fmax(1.0, gain_max);
	int n = 0;
	*truncated = false;
	/* w = 0 on the real axis: L(0) real */
	if (path->n > 0 && path->pt[0].on_axis && path->pt[0].w_rad_s == 0.0) {
		const double complex l0 = path->pt[0].L;
		if (isfinite(creal(l0)) && gmax * fabs(creal(l0)) > TUNE_PATH_SIGNIF)
			out[n++] = (struct tune_real_crossing){ 0.0, -1.0 / creal(l0) };
	}
	for (size_t i = 0; i + 1 < path->n; i++) {
		const struct tune_path_pt *a = &path->pt[i], *b = &path->pt[i + 1];
		if (!usable(a) || !usable(b) || a->w_rad_s <= 0.0)
			continue;
		const double ga = fn_at(a, FN_SINARG), gb = fn_at(b, FN_SINARG);
		double w;
		if (ga == 0.0)
			w = a->w_rad_s;
		else if (ga * gb < 0.0)
			w = brent(tf, FN_SINARG, a->w_rad_s, b->w_rad_s);
		else
			continue;
		if (!isfinite(w))
			return -1;
		const double complex l = tune_tf_eval_jw(tf, w);
		if (!(gmax * cabs(l) > TUNE_PATH_SIGNIF))
			continue; /* through the origin (a zero of L), or negligible */
		if (n == max) {
			*truncated = true;
			break;
		}
		out[n++] = (struct tune_real_crossing){ w, -1.0 / creal(l) };
	}
	return n;
}

static int gain_crossovers(const struct tune_tf *tf, const struct tune_path *path,
			   struct tune_margins *m)
{
	for (size_t i = 0; i + 1 < path->n; i++) {
		const struct tune_path_pt *a = &path->pt[i], *b = &path->pt[i + 1];
		if (!usable(a) || !usable(b) || a->w_rad_s <= 0.0)
			continue;
		const double fa = fn_at(a, FN_LOGMAG), fb = fn_at(b, FN_LOGMAG);
		double w;
		if (fa == 0.0)
			w = a->w_rad_s;
		else if (fa * fb < 0.0)
			w = brent(tf, FN_LOGMAG, a->w_rad_s, b->w_rad_s);
		else
			continue;
		if (!isfinite(w))
			return -1;
		if (m->n_gc == TUNE_MARGINS_MAX) {
			m->truncated = true;
			break;
		}
		const double complex l = tune_tf_eval_jw(tf, w);
		double pm = 180.0 + carg(l) * 180.0 / M_PI; /* (0, 360] */
		if (pm > 180.0)
			pm -= 360.0;
		const double lag = pm < 0.0 ? pm + 360.0 : pm; /* [0, 360) */
		m->gc[m->n_gc++] = (struct tune_gain_crossing){ w, pm, lag * M_PI / 180.0 / w };
	}
	return 0;
}

static void summarise(struct tune_margins *m)
{
	m->gm_up = m->gm_down = m->gm = INFINITY;
	m->w_gm_up_rad_s = m->w_gm_down_rad_s = m->w_gm_rad_s = NAN;
	for (int i = 0; i < m->n_real; i++) {
		const double k = m->real[i].k;
		if (k > 1.0 && k < m->gm_up) {
			m->gm_up = k;
			m->w_gm_up_rad_s = m->real[i].w_rad_s;
		} else if (k > 0.0 && k <= 1.0 && 1.0 / k < m->gm_down) {
			m->gm_down = 1.0 / k;
			m->w_gm_down_rad_s = m->real[i].w_rad_s;
		}
	}
	const bool up = m->gm_up <= m->gm_down;
	m->gm = up ? m->gm_up : m->gm_down;
	m->w_gm_rad_s = up ? m->w_gm_up_rad_s : m->w_gm_down_rad_s;

	m->pm_deg = m->w_pm_rad_s = m->dm_s = m->w_dm_rad_s = NAN;
	for (int i = 0; i < m->n_gc; i++) {
		const struct tune_gain_crossing *g = &m->gc[i];
		if (isnan(m->pm_deg) || fabs(g->pm_deg) < fabs(m->pm_deg)) {
			m->pm_deg = g->pm_deg;
			m->w_pm_rad_s = g->w_rad_s;
		}
		if (m->stable && (isnan(m->dm_s) || g->dm_s < m->dm_s)) {
			m->dm_s = g->dm_s;
			m->w_dm_rad_s = g->w_rad_s;
		}
	}
	if (m->stable && m->n_gc == 0)
		m->dm_s = INFINITY; /* |L| never reaches 1: no delay destabilises */
}

int tune_margins_compute(const struct tune_tf *tf, struct tune_margins *m, char err[TUNE_ERR_MAX])
{
	*m = (struct tune_margins){ 0 };
	struct tune_path_opts o = tune_path_defaults();
	o.has_target = true;
	o.target = -1.0;
	struct tune_path path;
	if (tune_path_build(tf, &o, &path, err) < 0)
		return -1;
	tune_nyquist_from_path(&path, 1.0, &m->ny);
	m->stable = tune_nyquist_stable(&m->ny);
	bool trunc = false;
	m->n_real = tune_real_crossings(tf, &path, 1.0, m->real, TUNE_MARGINS_MAX, &trunc);
	const int gc = m->n_real < 0 ? -1 : gain_crossovers(tf, &path, m);
	tune_path_free(&path);
	if (m->n_real < 0 || gc < 0) {
		snprintf(err, TUNE_ERR_MAX, "crossover refinement failed");
		return -1;
	}
	m->truncated |= trunc;
	summarise(m);
	return 0;
}

double tune_db(double x)
{
	return isinf(x) ? INFINITY : 20.0 * log10(x);
}
