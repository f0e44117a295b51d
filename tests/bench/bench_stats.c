/*
 * bench_stats.c - nearest-rank percentiles and medians (see bench_stats.h).
 * Invariant: the rank of quantile q over n samples is ceil(q * n), so p50 of
 * 1..100 is 50 and p99.9 of 10^6 samples is the 999000th smallest.
 */
#include <stdlib.h>

#include "tests/bench/bench_stats.h"

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
	return (x > y) - (x < y);
}

static int cmp_dbl(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Sample of quantile num/den over sorted v[0..n), n >= 1. */
static int64_t rank(const int64_t *v, size_t n, size_t num, size_t den)
{
	size_t r = (n * num + den - 1) / den; /* ceil(n * q), 1-based */
	if (r < 1)
		r = 1;
	return v[r - 1];
}

void bench_pct_compute(int64_t *v, size_t n, struct bench_pct *out)
{
	*out = (struct bench_pct){ .n = n };
	if (n == 0)
		return;
	qsort(v, n, sizeof *v, cmp_i64);
	double sum = 0;
	for (size_t i = 0; i < n; i++)
		sum += (double)v[i];
	out->min = v[0];
	out->p50 = rank(v, n, 1, 2);
	out->p99 = rank(v, n, 99, 100);
	out->p999 = rank(v, n, 999, 1000);
	out->max = v[n - 1];
	out->mean = sum / (double)n;
}

/* x / d rounded to nearest, for x >= 0 and d > 0. */
static int64_t div_round(int64_t x, int64_t d)
{
	return (x + d / 2) / d;
}

void bench_pct_scale(struct bench_pct *p, int64_t d)
{
	p->min = div_round(p->min, d);
	p->p50 = div_round(p->p50, d);
	p->p99 = div_round(p->p99, d);
	p->p999 = div_round(p->p999, d);
	p->max = div_round(p->max, d);
	p->mean /= (double)d;
}

double bench_median(double *v, size_t n)
{
	qsort(v, n, sizeof *v, cmp_dbl);
	return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
}
