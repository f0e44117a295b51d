/*
 * tune_sampled.c - exact discretisation of the held, delayed rig loop and
 * its eigenvalues (tune_sampled.h).
 *
 * Invariants
 *  - All GSL objects are freed on every path; GSL's abort handler is off
 *    while they run.
 *  - A delay that is a whole number of periods within 1e-12 T is taken as
 *    exactly whole (delta = 0), so rounding never creates a sliver interval.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>

#include "tools/rigtune/tune_sampled.h"

#define NX_MAX 4
#define NAUG_MAX 512

struct ss {
	int n;
	double a[NX_MAX][NX_MAX], b[NX_MAX];
	double c[NX_MAX], d; /* y = c x + d u */
};

static void build_ss(const struct tune_rig *r, double k, double zc, struct ss *m)
{
	memset(m, 0, sizeof *m);
	const struct plant_linear *l = &r->lin;
	const double j2 = l->j2_kg_m2;
	const double kp = r->k_ax_n_m * r->wob_kp_m_s_per_n, ki = r->wob_ki_m_s2_per_n;
	m->a[0][1] = -1.0;             /* windup' = -omega2 */
	m->a[1][0] = l->k_nm_rad / j2; /* J2 omega2' = k windup - D omega2 - a1 F */
	m->a[1][1] = -l->d_nms_rad / j2;
	if (!r->wob_loop) {
		m->n = 2;
		m->b[1] = -l->a1_nm_n / j2; /* F = u */
	} else {
		m->n = ki > 0.0 ? 4 : 3;
		m->a[1][2] = -l->a1_nm_n / j2;
		m->a[2][2] = -kp; /* F' = k_ax (kp (u - F) + I) */
		m->b[2] = kp;
		if (ki > 0.0) {
			m->a[2][3] = r->k_ax_n_m;
			m->a[3][2] = -ki; /* I' = ki (u - F) */
			m->b[3] = ki;
		}
	}
	/* y = -K domega2 - K zc omega2, domega2 = a[1] x + b[1] u */
	for (int j = 0; j < m->n; j++)
		m->c[j] = -k * m->a[1][j];
	m->c[1] -= k * zc;
	m->d = -k * m->b[1];
}

/* e^(A t) and int_0^t e^(A s) ds B, through the exponential of [[A B][0 0]] t. */
static int expm_pair(const struct ss *m, double t, double e[NX_MAX][NX_MAX], double g[NX_MAX])
{
	const int n = m->n;
	gsl_matrix *x = gsl_matrix_calloc((size_t)n + 1, (size_t)n + 1);
	gsl_matrix *ex = gsl_matrix_alloc((size_t)n + 1, (size_t)n + 1);
	int rc = -1;
	if (!x || !ex)
		goto out;
	for (int i = 0; i < n; i++) {
		for (int j = 0; j < n; j++)
			gsl_matrix_set(x, (size_t)i, (size_t)j, m->a[i][j] * t);
		gsl_matrix_set(x, (size_t)i, (size_t)n, m->b[i] * t);
	}
	if (gsl_linalg_exponential_ss(x, ex, GSL_PREC_DOUBLE) != GSL_SUCCESS)
		goto out;
	for (int i = 0; i < n; i++) {
		for (int j = 0; j < n; j++)
			e[i][j] = gsl_matrix_get(ex, (size_t)i, (size_t)j);
		g[i] = gsl_matrix_get(ex, (size_t)i, (size_t)n);
	}
	rc = 0;
out:
	if (x)
		gsl_matrix_free(x);
	if (ex)
		gsl_matrix_free(ex);
	return rc;
}

/* Fills the loop matrix M (size n + N + 1). */
static void loop_matrix(const struct ss *m, int nd, double delta_pos,
			const double phi[NX_MAX][NX_MAX], const double g0[NX_MAX],
			const double g1[NX_MAX], gsl_matrix *M)
{
	const int n = m->n, bN = n + nd; /* column of b[N] = y[k-N-1] */
	const size_t sz = M->size1;
	gsl_matrix_set_zero(M);
	/* y[k] as a row over the state: c x + d u(kT) */
	double cy[NAUG_MAX + NX_MAX] = { 0 };
	if (delta_pos > 0.0 || nd >= 1) {
		for (int j = 0; j < n; j++)
			cy[j] = m->c[j];
		cy[delta_pos > 0.0 ? bN : bN - 1] += m->d; /* u(kT) = y[k-N-1] or y[k-N] */
	} else {
		for (int j = 0; j < n; j++)
			cy[j] = m->c[j] / (1.0 - m->d); /* no delay at all: y = c x + d y */
	}
	for (int i = 0; i < n; i++) {
		for (int j = 0; j < n; j++)
			gsl_matrix_set(M, (size_t)i, (size_t)j, phi[i][j]);
		*gsl_matrix_ptr(M, (size_t)i, (size_t)bN) += g1[i];
		if (nd >= 1) {
			*gsl_matrix_ptr(M, (size_t)i, (size_t)(bN - 1)) += g0[i];
		} else {
			for (size_t j = 0; j < sz; j++)
				*gsl_matrix_ptr(M, (size_t)i, j) += g0[i] * cy[j];
		}
	}
	for (size_t j = 0; j < sz; j++)
		gsl_matrix_set(M, (size_t)n, j, cy[j]); /* b'[0] = y[k] */
	for (int r = 1; r <= nd; r++)
		gsl_matrix_set(M, (size_t)(n + r), (size_t)(n + r - 1), 1.0);
}

static int eig_max(gsl_matrix *M, struct tune_sampled *out)
{
	const size_t sz = M->size1;
	gsl_vector_complex *ev = gsl_vector_complex_alloc(sz);
	gsl_eigen_nonsymm_workspace *ws = gsl_eigen_nonsymm_alloc(sz);
	int rc = -1;
	if (!ev || !ws || gsl_eigen_nonsymm(M, ev, ws) != GSL_SUCCESS)
		goto out;
	double best = -1.0;
	for (size_t i = 0; i < sz; i++) {
		const gsl_complex z = gsl_vector_complex_get(ev, i);
		const double complex zc = CMPLX(GSL_REAL(z), GSL_IMAG(z));
		if (cabs(zc) > best || (cabs(zc) == best && cimag(zc) > cimag(out->z_max))) {
			best = cabs(zc);
			out->z_max = zc;
		}
	}
	rc = 0;
out:
	if (ev)
		gsl_vector_complex_free(ev);
	if (ws)
		gsl_eigen_nonsymm_free(ws);
	return rc;
}

int tune_sampled_analyse(const struct tune_rig *rig, double k, double zc, struct tune_sampled *out,
			 char err[TUNE_ERR_MAX])
{
	*out = (struct tune_sampled){ 0 };
	const double t = rig->hold_s;
	if (!(t > 0.0))
		return 0;
	out->applies = true;
	const double tau = rig->t_d_s + rig->t_smp_s + rig->t_a_s;
	int nd = (int)floor(tau / t);
	double delta = tau - nd * t;
	if (delta > t * (1.0 - 1e-12)) {
		nd++;
		delta = 0.0;
	} else if (delta < t * 1e-12) {
		delta = 0.0;
	}
	if (nd + 1 + NX_MAX > NAUG_MAX) {
		snprintf(err, TUNE_ERR_MAX,
			 "sampled-data model: delay %.4g s is over %d hold periods", tau,
			 NAUG_MAX - NX_MAX - 1);
		return -1;
	}
	struct ss m;
	build_ss(rig, k, zc, &m);
	double phi[NX_MAX][NX_MAX], e1[NX_MAX][NX_MAX], e0[NX_MAX][NX_MAX];
	double gt[NX_MAX], g0[NX_MAX], ig1[NX_MAX], g1[NX_MAX] = { 0 };
	gsl_error_handler_t *old = gsl_set_error_handler_off();
	int rc = -1;
	gsl_matrix *M = NULL;
	if (expm_pair(&m, t, phi, gt) < 0 || expm_pair(&m, t - delta, e0, g0) < 0)
		goto out;
	if (delta > 0.0) {
		if (expm_pair(&m, delta, e1, ig1) < 0)
			goto out;
		for (int i = 0; i < m.n; i++)
			for (int j = 0; j < m.n; j++)
				g1[i] += e0[i][j] * ig1[j]; /* e^(A(T-delta)) int_0^delta */
	}
	out->order = m.n + nd + 1;
	M = gsl_matrix_alloc((size_t)out->order, (size_t)out->order);
	if (!M)
		goto out;
	loop_matrix(&m, nd, delta, phi, g0, g1, M);
	if (eig_max(M, out) < 0)
		goto out;
	const double zmod = cabs(out->z_max);
	out->stable = zmod < 1.0;
	out->decay_per_s = zmod > 0.0 ? -log(zmod) / t : INFINITY;
	out->s_equiv = zmod > 0.0 ? clog(out->z_max) / t : -INFINITY;
	rc = 0;
out:
	gsl_set_error_handler(old);
	if (M)
		gsl_matrix_free(M);
	if (rc < 0)
		snprintf(err, TUNE_ERR_MAX,
			 "sampled-data model: matrix exponential or eigenvalues "
			 "failed");
	return rc;
}
