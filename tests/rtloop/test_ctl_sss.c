/*
 * test_ctl_sss.c - the sliding window (min/max/mean against a brute-force
 * reference on random data and irregular times, expiry, overruns, no sum
 * drift) and stick-slip severity on synthetic signals with known answers:
 * a sinusoid, a stick-slip square wave, a reversing bit, the torque version,
 * and the validity rules.
 */
#include <math.h>
#include <stdlib.h>

#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"
#include "rtloop/ctl_sss.h"
#include "rtloop/ctl_window.h"

#define MS 1000000LL

struct win {
	struct ctl_window w;
	void *mem;
};

static void win_init(struct win *w, size_t cap, double window_s)
{
	w->mem = malloc(ctl_window_bytes(cap));
	assert_non_null(w->mem);
	ctl_window_init(&w->w, cap, w->mem, window_s);
}

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint64_t next(void)
{
	rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
	return rng;
}

/* Random values at random (non-decreasing) times: the window agrees with a
 * brute-force scan of the samples with t > now - window. */
static void test_window_matches_brute_force(void **state)
{
	(void)state;
	enum { N = 20000 };
	static int64_t ts[N];
	static double vs[N];
	struct win w;
	const double window_s = 0.050;
	win_init(&w, 64, window_s); /* at most 52 samples in 50 ms */
	int64_t t = 0;
	for (int i = 0; i < N; i++) {
		/* 1 to 3 ms apart, every 100th at the same time as the one before */
		t += i % 100 == 99 ? 0 : (int64_t)(1 + next() % 3) * MS;
		ts[i] = t;
		vs[i] = (double)(next() % 2001) / 10.0 - 100.0;
		if (i % 500 == 0)
			vs[i] = 1e6; /* spikes */
		ctl_window_push(&w.w, t, vs[i]);
		double mn = INFINITY, mx = -INFINITY, sum = 0;
		size_t n = 0;
		for (int j = i; j >= 0 && ts[j] > t - (int64_t)(window_s * 1e9); j--) {
			mn = fmin(mn, vs[j]);
			mx = fmax(mx, vs[j]);
			sum += vs[j];
			n++;
		}
		struct ctl_window_stats s;
		ctl_window_stats(&w.w, t, &s);
		assert_int_equal(s.n, n);
		assert_double_equal(s.min, mn, 0);
		assert_double_equal(s.max, mx, 0);
		assert_double_equal(s.mean, sum / (double)n, 1e-6);
	}
	assert_int_equal(w.w.overruns, 0);
	free(w.mem);
}

/* Without pushes the samples expire and the window empties. */
static void test_window_expires(void **state)
{
	(void)state;
	struct win w;
	win_init(&w, 16, 0.010);
	for (int i = 0; i < 10; i++)
		ctl_window_push(&w.w, i * MS, i);
	struct ctl_window_stats s;
	ctl_window_expire(&w.w, 15 * MS);
	ctl_window_stats(&w.w, 15 * MS, &s);
	assert_int_equal(s.n, 4); /* t = 6..9 > 5 */
	assert_double_equal(s.min, 6, 0);
	assert_double_equal(s.mean, 7.5, 1e-12);
	ctl_window_expire(&w.w, 30 * MS);
	ctl_window_stats(&w.w, 30 * MS, &s);
	assert_int_equal(s.n, 0);
	assert_false(s.full);
	/* after emptying, "full" needs a whole window again */
	ctl_window_push(&w.w, 31 * MS, 1);
	ctl_window_stats(&w.w, 35 * MS, &s);
	assert_false(s.full);
	ctl_window_push(&w.w, 41 * MS, 1);
	ctl_window_stats(&w.w, 41 * MS, &s);
	assert_true(s.full);
	free(w.mem);
}

/* A full ring drops its oldest sample, counted, and stays consistent. */
static void test_window_overrun(void **state)
{
	(void)state;
	struct win w;
	win_init(&w, 8, 1.0);
	for (int i = 0; i < 20; i++)
		ctl_window_push(&w.w, i * MS, 20 - i);
	struct ctl_window_stats s;
	ctl_window_stats(&w.w, 19 * MS, &s);
	assert_int_equal(w.w.overruns, 12);
	assert_int_equal(s.n, 8);
	assert_double_equal(s.max, 8, 0); /* values 8..1 remain */
	assert_double_equal(s.min, 1, 0);
	free(w.mem);
}

/* A large offset and millions of pushes: the running sum does not drift. */
static void test_window_sum_does_not_drift(void **state)
{
	(void)state;
	struct win w;
	win_init(&w, 1002, 1.0);
	double last[1000];
	for (int i = 0; i < 2000000; i++) {
		double v = 1e8 + (double)(next() % 1000000) * 1.234567e-4;
		last[i % 1000] = v;
		ctl_window_push(&w.w, (int64_t)i * MS, v);
	}
	double sum = 0;
	for (int i = 0; i < 1000; i++)
		sum += last[i];
	struct ctl_window_stats s;
	ctl_window_stats(&w.w, (int64_t)1999999 * MS, &s);
	assert_int_equal(s.n, 1000);
	assert_double_equal(s.mean, sum / 1000, 1e-6);
	free(w.mem);
}

/* A huge spike absorbs the small values added while it is in a plain
 * running sum; when it leaves, the sum is wrong by all of them. The
 * compensated sum keeps them. */
static void test_window_spike_does_not_poison_mean(void **state)
{
	(void)state;
	struct win w;
	win_init(&w, 12, 0.010);
	ctl_window_push(&w.w, 0, 1e17);
	for (int i = 1; i <= 40; i++) {
		ctl_window_push(&w.w, i * MS, 1.0);
		struct ctl_window_stats s;
		ctl_window_stats(&w.w, i * MS, &s);
		if (i >= 10) /* the spike has left */
			assert_double_equal(s.mean, 1.0, 1e-12);
	}
	struct ctl_window_stats s;
	ctl_window_stats(&w.w, 40 * MS, &s);
	assert_int_equal(s.n, 10);
	assert_double_equal(s.mean, 1.0, 1e-12);
	assert_double_equal(s.max, 1.0, 0);
	free(w.mem);
}

struct sss {
	struct ctl_sss s;
	void *mem;
};

static void sss_init(struct sss *x, double window_s, double period_s)
{
	size_t cap = ctl_sss_capacity(window_s, period_s);
	x->mem = malloc(ctl_sss_bytes(cap));
	assert_non_null(x->mem);
	ctl_sss_init(&x->s, cap, x->mem, window_s);
}

/* Feeds omega2(t) at 100 Hz for `seconds`, returns the last evaluation. */
static struct ctl_sss_out run_omega(double (*f)(double), double seconds)
{
	struct sss x;
	sss_init(&x, 5.0, 0.001);
	struct ctl_sss_out o = { 0 };
	for (int k = 0; k <= (int)lround(seconds * 100); k++) {
		int64_t t = (int64_t)k * 10 * MS;
		ctl_sss_push_omega2(&x.s, t, f(k * 0.01));
		ctl_sss_eval(&x.s, t, &o);
	}
	free(x.mem);
	return o;
}

static double sine(double t)
{
	return 10 + 5 * sin(2 * M_PI * t); /* 1 Hz: sampled extremes exact (t = .25, .75) */
}

/* stick 0.4 s at 0, slip 0.6 s at 25 rad/s: max 25, min 0, mean 15 */
static double stickslip(double t)
{
	double ph = t - floor(t + 1e-9);
	return ph < 0.4 - 1e-9 ? 0 : 25;
}

/* severe: backward to -2 rad/s for 0.2 s, 20 rad/s for 0.8 s: mean 15.6 */
static double reversing(double t)
{
	double ph = t - floor(t + 1e-9);
	return ph < 0.2 - 1e-9 ? -2 : 20;
}

static void test_sss_known_answers(void **state)
{
	(void)state;
	struct ctl_sss_out o = run_omega(sine, 10);
	assert_true(o.valid);
	assert_double_equal(o.sss, 0.5, 0.002); /* (2 * 5) / (2 * 10) */
	assert_double_equal(o.omega2_stats.mean, 10, 0.02);

	o = run_omega(stickslip, 10);
	assert_true(o.valid);
	assert_double_equal(o.sss, 25.0 / (2 * 15), 0.01);

	o = run_omega(reversing, 10);
	assert_true(o.valid);
	assert_double_equal(o.sss, 22.0 / (2 * 15.6), 0.01);
	assert_double_equal(o.omega2_stats.min, -2, 0);
}

static double steady(double t)
{
	(void)t;
	return 10.47;
}

static double half_stopped(double t)
{
	double ph = t - floor(t + 1e-9);
	return ph < 0.5 - 1e-9 ? 0 : 21;
}

static void test_sss_steady_and_severe(void **state)
{
	(void)state;
	struct ctl_sss_out o = run_omega(steady, 6);
	assert_true(o.valid);
	assert_double_equal(o.sss, 0, 0);
	o = run_omega(half_stopped, 6); /* max 21, mean 10.5: SSS = 1 */
	assert_double_equal(o.sss, 1.0, 0.01);
}

/* Not valid before a full window, nor with a mean near zero. */
static void test_sss_validity(void **state)
{
	(void)state;
	struct ctl_sss_out o = run_omega(sine, 4.9);
	assert_false(o.valid);
	assert_double_equal(o.sss, 0, 0);
	o = run_omega(sine, 5.0);
	assert_true(o.valid);
	struct ctl_window_stats st = { .n = 100, .min = -1, .max = 1, .mean = 0.001, .full = true };
	bool valid = true;
	assert_double_equal(ctl_sss_of(&st, CTL_SSS_MIN_OMEGA_RAD_S, &valid), 0, 0);
	assert_false(valid);
}

/* Torque version at 1 kHz: TOB = 0.08 + 0.02 sin(2 pi 2 t) -> 0.25. */
static void test_sss_tob(void **state)
{
	(void)state;
	struct sss x;
	sss_init(&x, 5.0, 0.001);
	struct ctl_sss_out o;
	for (int k = 0; k <= 6000; k++) {
		int64_t t = (int64_t)k * MS;
		ctl_sss_push_tob(&x.s, t, 0.08 + 0.02 * sin(2 * M_PI * 2 * k * 1e-3));
		ctl_sss_eval(&x.s, t, &o);
	}
	assert_true(o.valid_tob);
	assert_false(o.valid); /* no omega2 at all */
	assert_double_equal(o.sss_tob, 0.25, 1e-3);
	assert_int_equal(x.s.tob.overruns, 0);
	assert_int_equal(o.tob_stats.n, 5000);
	free(x.mem);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_window_matches_brute_force),
		cmocka_unit_test(test_window_expires),
		cmocka_unit_test(test_window_overrun),
		cmocka_unit_test(test_window_sum_does_not_drift),
		cmocka_unit_test(test_window_spike_does_not_poison_mean),
		cmocka_unit_test(test_sss_known_answers),
		cmocka_unit_test(test_sss_steady_and_severe),
		cmocka_unit_test(test_sss_validity),
		cmocka_unit_test(test_sss_tob),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
