/*
 * bench_stats.h - order statistics of the benchmark's samples: latency
 * percentiles (nearest rank) and the median of repeated throughput runs.
 * Invariant: a percentile is always one of the measured samples, never an
 * interpolation.
 */
#ifndef RTRIG_TESTS_BENCH_STATS_H
#define RTRIG_TESTS_BENCH_STATS_H

#include <stddef.h>
#include <stdint.h>

struct bench_pct {
	size_t n;
	int64_t min, p50, p99, p999, max;
	double mean;
};

/* Sorts v[0..n) in place and fills *out; n == 0 gives all zeros. */
void bench_pct_compute(int64_t *v, size_t n, struct bench_pct *out);

/* Divides every statistic by d > 0, rounding to nearest (round trip ->
 * one way); samples must be >= 0. */
void bench_pct_scale(struct bench_pct *p, int64_t d);

/* Median of v[0..n) (sorts v); n >= 1. */
double bench_median(double *v, size_t n);

#endif
