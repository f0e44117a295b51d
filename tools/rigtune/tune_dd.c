/*
 * tune_dd.c - D-decomposition: boundary locus, row scan, region tests and
 * labelling (tune_dd.h).
 *
 * Invariants
 *  - Arrays grow by doubling through grow(); every allocation is checked
 *    and tune_dd_free() releases everything on success and on failure.
 *  - Critical gains on a row are sorted and de-duplicated (relative 1e-9)
 *    before they split the row; only gains strictly inside the window
 *    split it.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "tools/rigtune/tune_dd.h"
#include "tools/rigtune/tune_margins.h"
#include "tools/rigtune/tune_nyquist.h"
#include "tools/rigtune/tune_path.h"
#include "tools/rigtune/tune_rig.h"

#define MAX_CRIT 256

static int grow(void **p, size_t *cap, size_t n, size_t size)
{
	if (n < *cap)
		return 0;
	const size_t c = *cap ? 2 * *cap : 256;
	void *q = realloc(*p, c * size);
	if (!q)
		return -1;
	*p = q;
	*cap = c;
	return 0;
}

static int cmp_double(const void *a, const void *b)
{
	const double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static int locus(const struct tune_tf *g, const struct tune_dd_opts *o, struct tune_dd *dd,
		 char err[TUNE_ERR_MAX])
{
	const double kspan = fmax(fabs(o->k_min), fabs(o->k_max));
	const double zspan = fmax(fabs(o->zc_min), fabs(o->zc_max));
	struct tune_path_opts po = tune_path_defaults();
	po.gain_max = 1e3 * kspan * fmax(1.0, zspan);
	struct tune_path path;
	if (tune_path_build(g, &po, &path, err) < 0)
		return -1;
	size_t cap = 0;
	bool inside_prev = false;
	const double kw = o->k_max - o->k_min, zw = o->zc_max - o->zc_min;
	for (size_t i = 0; i < path.n; i++) {
		const struct tune_path_pt *p = &path.pt[i];
		if (!p->on_axis || p->w_rad_s <= 0.0 || cabs(p->L) == 0.0)
			continue;
		const double complex h = -1.0 / p->L;
		const double k = cimag(h) / p->w_rad_s, kzc = creal(h), zc = kzc / k;
		/* keep what falls in the window enlarged by its own size */
		const bool inside = k >= o->k_min - kw && k <= o->k_max + kw &&
				    zc >= o->zc_min - zw && zc <= o->zc_max + zw;
		if (!inside && !inside_prev)
			continue;
		if (grow((void **)&dd->locus, &cap, dd->nlocus + 1, sizeof *dd->locus) < 0)
			goto oom;
		dd->locus[dd->nlocus++] =
			inside ? (struct tune_dd_locus_pt){ p->w_rad_s, k, kzc, zc }
			       : (struct tune_dd_locus_pt){ NAN, NAN, NAN, NAN };
		inside_prev = inside;
	}
	tune_path_free(&path);
	return 0;
oom:
	tune_path_free(&path);
	snprintf(err, TUNE_ERR_MAX, "out of memory tracing the D-decomposition locus");
	return -1;
}

/* Tests the interval at k: Nyquist count from the row's path, recounted on a
 * path of its own when the row's samples do not resolve it. */
static int test_gain(const struct tune_tf *l0, const struct tune_path *path, double k,
		     struct tune_nyquist *ny, char err[TUNE_ERR_MAX])
{
	tune_nyquist_from_path(path, k, ny);
	if (!ny->marginal || k == 0.0)
		return 0;
	return tune_nyquist_count(l0, k, ny, err);
}

static int scan_row(const struct tune_tf *g, const struct tune_dd_opts *o, int row, double zc,
		    struct tune_dd *dd, size_t *cap, char err[TUNE_ERR_MAX])
{
	struct tune_tf l0;
	if (tune_kc_apply(g, 1.0, zc, &l0) < 0) {
		snprintf(err, TUNE_ERR_MAX, "loop degree overflow");
		return -1;
	}
	struct tune_path_opts po = tune_path_defaults();
	po.gain_max = fmax(fabs(o->k_min), fabs(o->k_max));
	struct tune_path path;
	if (tune_path_build(&l0, &po, &path, err) < 0)
		return -1;
	struct tune_real_crossing rc[MAX_CRIT];
	bool trunc;
	const int nrc = tune_real_crossings(&l0, &path, po.gain_max, rc, MAX_CRIT, &trunc);
	if (nrc < 0) {
		tune_path_free(&path);
		snprintf(err, TUNE_ERR_MAX, "crossing refinement failed on the row zc = %g", zc);
		return -1;
	}
	double edge[MAX_CRIT + 2];
	int ne = 0;
	edge[ne++] = o->k_min;
	for (int i = 0; i < nrc; i++)
		if (rc[i].k > o->k_min && rc[i].k < o->k_max)
			edge[ne++] = rc[i].k;
	qsort(edge + 1, (size_t)(ne - 1), sizeof edge[0], cmp_double);
	int u = 1;
	for (int i = 1; i < ne; i++)
		if (edge[i] - edge[u - 1] > 1e-9 * fmax(fabs(edge[i]), 1e-12))
			edge[u++] = edge[i];
	ne = u;
	edge[ne++] = o->k_max;
	for (int i = 0; i + 1 < ne; i++) {
		const double lo = edge[i], hi = edge[i + 1];
		double kt = 0.0;
		if (!(lo <= 0.0 && hi >= 0.0))
			kt = -1.0 / (0.5 * (-1.0 / lo - 1.0 / hi)); /* midway in -1/K */
		struct tune_nyquist ny;
		if (test_gain(&l0, &path, kt, &ny, err) < 0) {
			tune_path_free(&path);
			return -1;
		}
		if (grow((void **)&dd->iv, cap, dd->niv + 1, sizeof *dd->iv) < 0) {
			tune_path_free(&path);
			snprintf(err, TUNE_ERR_MAX, "out of memory in the D-decomposition");
			return -1;
		}
		dd->iv[dd->niv++] = (struct tune_dd_interval){ .row = row,
							       .zc = zc,
							       .k_lo = lo,
							       .k_hi = hi,
							       .k_test = kt,
							       .z_rhp = ny.z_rhp,
							       .marginal = ny.marginal,
							       .region = -1 };
		dd->nstable += !ny.marginal && ny.z_rhp == 0;
	}
	dd->p_rhp = path.p_rhp;
	tune_path_free(&path);
	return 0;
}

static int find(int *parent, int i)
{
	while (parent[i] != i)
		i = parent[i] = parent[parent[i]];
	return i;
}

static int label(struct tune_dd *dd, char err[TUNE_ERR_MAX])
{
	int *parent = malloc((dd->niv ? dd->niv : 1) * sizeof *parent);
	if (!parent)
		goto oom;
	for (size_t i = 0; i < dd->niv; i++)
		parent[i] = (int)i;
	/* intervals are in row order: compare each with the next row's */
	size_t start_next = 0;
	for (size_t i = 0; i < dd->niv; i++) {
		while (start_next < dd->niv && dd->iv[start_next].row <= dd->iv[i].row)
			start_next++;
		for (size_t j = start_next; j < dd->niv && dd->iv[j].row == dd->iv[i].row + 1;
		     j++) {
			const struct tune_dd_interval *a = &dd->iv[i], *b = &dd->iv[j];
			if (a->z_rhp == b->z_rhp && a->marginal == b->marginal &&
			    fmax(a->k_lo, b->k_lo) < fmin(a->k_hi, b->k_hi))
				parent[find(parent, (int)i)] = find(parent, (int)j);
		}
	}
	dd->rg = malloc((dd->niv ? dd->niv : 1) * sizeof *dd->rg);
	if (!dd->rg) {
		free(parent);
		goto oom;
	}
	for (size_t i = 0; i < dd->niv; i++) {
		const int r = find(parent, (int)i);
		/* regions in order of first appearance; rg[].id holds a member
		 * interval until the end */
		size_t id;
		for (id = 0; id < dd->nrg; id++)
			if (find(parent, dd->rg[id].id) == r)
				break;
		struct tune_dd_interval *v = &dd->iv[i];
		if (id == dd->nrg) {
			dd->rg[dd->nrg++] = (struct tune_dd_region){ .id = (int)i,
								     .z_rhp = v->z_rhp,
								     .marginal = v->marginal,
								     .k_test = v->k_test,
								     .zc_test = v->zc,
								     .k_lo = v->k_lo,
								     .k_hi = v->k_hi,
								     .zc_lo = v->zc,
								     .zc_hi = v->zc };
		}
		struct tune_dd_region *g = &dd->rg[id];
		g->k_lo = fmin(g->k_lo, v->k_lo);
		g->k_hi = fmax(g->k_hi, v->k_hi);
		g->zc_lo = fmin(g->zc_lo, v->zc);
		g->zc_hi = fmax(g->zc_hi, v->zc);
		g->nintervals++;
		v->region = (int)id;
	}
	for (size_t id = 0; id < dd->nrg; id++)
		dd->rg[id].id = (int)id;
	free(parent);
	return 0;
oom:
	snprintf(err, TUNE_ERR_MAX, "out of memory labelling the D-decomposition regions");
	return -1;
}

int tune_dd_compute(const struct tune_tf *g, const struct tune_dd_opts *o, struct tune_dd *dd,
		    char err[TUNE_ERR_MAX])
{
	*dd = (struct tune_dd){ 0 };
	if (!(o->k_min < o->k_max) || !(o->zc_min <= o->zc_max) || o->rows < 2) {
		snprintf(err, TUNE_ERR_MAX,
			 "D-decomposition window: need k_min < k_max, "
			 "zc_min <= zc_max and at least 2 rows");
		return -1;
	}
	const double complex g0 = tune_tf_eval(g, 0.0);
	dd->real_root_boundary = isfinite(creal(g0)) && cabs(g0) > 0.0;
	dd->real_root_kzc = dd->real_root_boundary ? -1.0 / creal(g0) : NAN;
	if (locus(g, o, dd, err) < 0)
		goto fail;
	size_t cap = 0;
	for (int r = 0; r < o->rows; r++) {
		const double zc = o->zc_min + (o->zc_max - o->zc_min) * r / (o->rows - 1);
		if (scan_row(g, o, r, zc, dd, &cap, err) < 0)
			goto fail;
	}
	if (label(dd, err) < 0)
		goto fail;
	return 0;
fail:
	tune_dd_free(dd);
	return -1;
}

void tune_dd_free(struct tune_dd *dd)
{
	free(dd->locus);
	free(dd->iv);
	free(dd->rg);
	*dd = (struct tune_dd){ 0 };
}

int tune_dd_region_at(const struct tune_dd *dd, double k, double zc)
{
	int best = -1;
	double dz = INFINITY;
	for (size_t i = 0; i < dd->niv; i++) {
		const struct tune_dd_interval *v = &dd->iv[i];
		if (k < v->k_lo || k > v->k_hi)
			continue;
		if (fabs(v->zc - zc) < dz) {
			dz = fabs(v->zc - zc);
			best = v->region;
		}
	}
	return best;
}
