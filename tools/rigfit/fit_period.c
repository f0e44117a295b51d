/*
 * fit_period.c - see fit_period.h. Invariants kept here: the moving mean
 * uses prefix sums (O(n)) and, near the ends, only the samples that exist;
 * the FFT length is a power of two at least 2n, so the circular
 * correlation equals the linear one for every lag below n.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_fft_real.h>

#include "tools/rigfit/fit_period.h"

static void detrend(const double *x, size_t n, size_t half, double *y, double *pre)
{
	pre[0] = 0;
	for (size_t i = 0; i < n; i++)
		pre[i + 1] = pre[i] + x[i];
	for (size_t i = 0; i < n; i++) {
		size_t a = i > half ? i - half : 0, b = i + half + 1 < n ? i + half + 1 : n;
		y[i] = x[i] - (pre[b] - pre[a]) / (double)(b - a);
	}
}

static int cmp_double(const void *a, const void *b)
{
	double u = *(const double *)a, v = *(const double *)b;
	return (u > v) - (u < v);
}

static void crossings(const double *y, size_t n, double dt, double h, double *tz,
		      struct fit_period *p)
{
	size_t m = 0;
	int armed = 0;
	double last_up = NAN;
	for (size_t i = 1; i < n; i++) {
		if (y[i - 1] <= 0 && y[i] > 0) /* interpolated zero crossing */
			last_up = ((double)(i - 1) + y[i - 1] / (y[i - 1] - y[i])) * dt;
		if (y[i] < -h)
			armed = 1;
		else if (armed && y[i] > h && isfinite(last_up)) {
			tz[m++] = last_up;
			armed = 0;
		}
	}
	p->zc_cycles = m > 1 ? m - 1 : 0;
	p->zc_period_s = p->zc_mean_s = p->zc_std_s = NAN;
	if (m < 2)
		return;
	double s = 0, s2 = 0;
	for (size_t k = 0; k + 1 < m; k++) {
		tz[k] = tz[k + 1] - tz[k];
		s += tz[k];
		s2 += tz[k] * tz[k];
	}
	size_t c = m - 1;
	p->zc_mean_s = s / (double)c;
	p->zc_std_s = c > 1 ? sqrt(fmax(0, (s2 - s * s / (double)c) / (double)(c - 1))) : 0;
	qsort(tz, c, sizeof *tz, cmp_double);
	p->zc_period_s = c % 2 ? tz[c / 2] : 0.5 * (tz[c / 2 - 1] + tz[c / 2]);
}

/* Autocorrelation r[0..n) of y by FFT into buf (length N >= 2n, power of 2). */
static int autocorr(const double *y, size_t n, double *buf, size_t N)
{
	memset(buf, 0, N * sizeof *buf);
	memcpy(buf, y, n * sizeof *y);
	if (gsl_fft_real_radix2_transform(buf, 1, N))
		return -1;
	/* halfcomplex: buf[k] = Re X_k, buf[N-k] = Im X_k; power into the real parts */
	buf[0] *= buf[0];
	buf[N / 2] *= buf[N / 2];
	for (size_t k = 1; k < N / 2; k++) {
		buf[k] = buf[k] * buf[k] + buf[N - k] * buf[N - k];
		buf[N - k] = 0;
	}
	return gsl_fft_halfcomplex_radix2_inverse(buf, 1, N) ? -1 : 0;
}

static void acf_peak(const double *r, size_t n, double dt, struct fit_period *p)
{
	p->acf_period_s = p->acf_peak = NAN;
	if (!(r[0] > 0))
		return;
	size_t lim = n / 2, z = 1;
	while (z < lim && r[z] > 0)
		z++;
	if (z >= lim)
		return;
	double best = 0;
	for (size_t k = z; k < lim; k++)
		best = fmax(best, r[k]);
	if (!(best > 0))
		return;
	for (size_t k = z + 1; k + 1 < lim; k++) {
		if (!(r[k] >= r[k - 1] && r[k] > r[k + 1] && r[k] >= 0.5 * best))
			continue;
		double den = r[k - 1] - 2 * r[k] + r[k + 1];
		double off = den < 0 ? 0.5 * (r[k - 1] - r[k + 1]) / den : 0;
		p->acf_period_s = ((double)k + off) * dt;
		p->acf_peak = r[k] / r[0];
		return;
	}
}

int fit_period(const double *x, size_t n, double dt_s, double detrend_s, struct fit_period *p,
	       char err[FIT_ERR_MAX])
{
	memset(p, 0, sizeof *p);
	p->zc_period_s = p->zc_mean_s = p->zc_std_s = p->acf_period_s = p->acf_peak = NAN;
	if (n < 4)
		return 0;
	size_t N = 1;
	while (N < 2 * n)
		N *= 2;
	double *y = malloc(n * sizeof *y), *pre = malloc((n + 1) * sizeof *pre);
	double *buf = malloc(N * sizeof *buf);
	int rc = -1;
	if (!y || !pre || !buf) {
		snprintf(err, FIT_ERR_MAX, "out of memory for %zu samples", n);
		goto out;
	}
	size_t half = (size_t)(0.5 * detrend_s / dt_s);
	detrend(x, n, half, y, pre);
	double s2 = 0;
	for (size_t i = 0; i < n; i++)
		s2 += y[i] * y[i];
	p->detrended_std = sqrt(s2 / (double)n);
	crossings(y, n, dt_s, 0.25 * p->detrended_std, pre, p);
	if (autocorr(y, n, buf, N) < 0) {
		snprintf(err, FIT_ERR_MAX, "autocorrelation: FFT failed");
		goto out;
	}
	acf_peak(buf, n, dt_s, p);
	rc = 0;
out:
	free(y);
	free(pre);
	free(buf);
	return rc;
}
