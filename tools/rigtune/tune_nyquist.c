/*
 * tune_nyquist.c - encirclement count (tune_nyquist.h).
 *
 * Invariants
 *  - The winding is a sum of principal arguments of ratios (L_i+1 - q) /
 *    (L_i - q): exact for a polyline whose steps each turn by less than
 *    pi about q, which the path's resolution rule and the 2 rad check
 *    guarantee.
 *  - The tail from j w_hi to j inf is closed with arg((L_inf - q) /
 *    (L(j w_hi) - q)), valid because |L| beyond w_hi stays below the
 *    significance level (tune_path.h).
 */
#include <math.h>

#include "tools/rigtune/tune_nyquist.h"

double tune_nyquist_winding(const struct tune_path *path, double complex q, bool *ok)
{
	*ok = path->resolved && path->n > 0;
	if (!*ok)
		return NAN;
	const double scale = fmax(1e-300, cabs(q));
	double sum = 0.0;
	double complex prev = path->pt[0].L - q;
	for (size_t i = 0; i < path->n; i++) {
		const double complex d = path->pt[i].L - q;
		if (!isfinite(creal(d)) || !isfinite(cimag(d)) || cabs(d) < 1e-12 * scale) {
			*ok = false;
			return NAN;
		}
		if (i > 0) {
			const double step = carg(d / prev);
			if (fabs(step) > 2.0)
				*ok = false;
			sum += step;
		}
		prev = d;
	}
	const double complex dinf = path->l_inf - q;
	if (cabs(dinf) < 1e-12 * scale) {
		*ok = false;
		return NAN;
	}
	sum += carg(dinf / prev);
	/* the contour is clockwise: N = -(total change of arg) / 2 pi */
	return -2.0 * sum / (2.0 * M_PI);
}

void tune_nyquist_from_path(const struct tune_path *path, double k, struct tune_nyquist *out)
{
	out->p_rhp = path->p_rhp;
	out->p_axis = path->p_axis;
	out->marginal = false;
	if (k == 0.0) {
		out->winding = 0.0;
		out->n_cw = 0;
		out->z_rhp = path->p_rhp;
		out->marginal = path->p_axis > 0; /* open-loop poles on the axis */
		return;
	}
	bool ok;
	const double n = tune_nyquist_winding(path, -1.0 / k, &ok);
	out->winding = n;
	if (!ok || !(fabs(n - round(n)) <= 0.05)) {
		out->marginal = true;
		out->n_cw = ok ? (int)lround(n) : 0;
		out->z_rhp = out->n_cw + path->p_rhp;
		return;
	}
	out->n_cw = (int)lround(n);
	out->z_rhp = out->n_cw + path->p_rhp;
	if (out->z_rhp < 0)
		out->marginal = true; /* inconsistent: numerically unreliable */
}

int tune_nyquist_count(const struct tune_tf *tf, double k, struct tune_nyquist *out,
		       char err[TUNE_ERR_MAX])
{
	struct tune_path_opts o = tune_path_defaults();
	o.gain_max = fabs(k);
	if (k != 0.0) {
		o.has_target = true;
		o.target = -1.0 / k;
	}
	struct tune_path path;
	if (tune_path_build(tf, &o, &path, err) < 0)
		return -1;
	tune_nyquist_from_path(&path, k, out);
	tune_path_free(&path);
	return 0;
}

bool tune_nyquist_stable(const struct tune_nyquist *ny)
{
	return !ny->marginal && ny->z_rhp == 0;
}
