/*
 * test_fit_law.c - the rock-bit law fit (tools/rigfit/fit_law.h) on
 * synthetic plateaus drawn from the law with known mu, a, b: exact
 * recovery without noise (and the log-linear start exact too), recovery
 * with noise and intervals that contain the truth, the intervals' coverage
 * over many noisy data sets (a calibrated 95% interval misses about 1 in
 * 20), weights that tame a noisy plateau, the smoothing factor handled
 * (ignoring it biases b when slow plateaus are kept; fitting RPM0
 * recovers it), and the designs that cannot identify the law refused.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "tests/testutil.h"
#include "tools/rigfit/fit_law.h"
#include "tools/rigsim/prng.h"

static const double TRUTH[FIT_NP] = { 0.07, 0.6, -0.49, 5 };

/* The paper's sweep: WOB 20..100 N x 50..600 RPM, sigma per plateau. */
static size_t grid(struct fit_law_point *pt, double rpm_first, double sigma, struct prng *g,
		   const double truth[FIT_NP])
{
	size_t n = 0;
	for (int i = 0; i < 5; i++)
		for (int j = 0; j < 12; j++) {
			double F = 20 + 20 * i, R = rpm_first + (600 - rpm_first) * j / 11.0;
			double tau = fit_law_eval(truth, F, R);
			pt[n++] = (struct fit_law_point){ .wob_n = F, .rpm = R,
							  .tob_nm = tau + (g ? sigma * prng_gauss(g) : 0),
							  .sigma_nm = sigma };
		}
	return n;
}

static void fit_ok(const struct fit_law_point *pt, size_t n, const struct fit_law_opts *o,
		   struct fit_law_result *r)
{
	char err[FIT_ERR_MAX];
	if (fit_law(pt, n, o, r, NULL, err) < 0)
		fail_msg("fit failed: %s", err);
}

static void test_noiseless_exact(void **state)
{
	(void)state;
	struct fit_law_point pt[60];
	size_t n = grid(pt, 50, 1e-5, NULL, TRUTH);
	struct fit_law_opts o = { .rpm0_rpm = 5, .weighted = true };
	struct fit_law_result r;
	fit_ok(pt, n, &o, &r);
	for (int k = 0; k < 3; k++) {
		assert_true(fabs(r.p[k] - TRUTH[k]) < 1e-9 * fabs(TRUTH[k]));
		/* log(tau / s) is exactly linear in log F, log RPM: the start is exact too */
		assert_true(fabs(r.start[k] - TRUTH[k]) < 1e-9 * fabs(TRUTH[k]));
	}
	assert_true(r.r2 > 1 - 1e-15);
	assert_true(r.rms_nm < 1e-12);
	assert_int_equal(r.dof, 57);
	assert_true(fabs(r.t975 - 2.0025) < 1e-4); /* Student t(0.975, 57) */
}

static void test_noisy_recovers_and_contains(void **state)
{
	(void)state;
	struct prng g;
	prng_seed(&g, 2024);
	struct fit_law_point pt[60];
	/* 1e-3 N·m: 1-5% of the torques, far noisier than the rig's means */
	size_t n = grid(pt, 50, 1e-3, &g, TRUTH);
	struct fit_law_opts o = { .rpm0_rpm = 5, .weighted = true };
	struct fit_law_result r;
	fit_ok(pt, n, &o, &r);
	for (int k = 0; k < 3; k++) {
		print_message("  %s: %.5f ± %.5f, 95%% [%.5f, %.5f], truth %.3f, start %.5f\n",
			      (const char *[]){ "mu", "a", "b" }[k], r.p[k], r.se[k], r.lo[k], r.hi[k],
			      TRUTH[k], r.start[k]);
		assert_true(fabs(r.p[k] / TRUTH[k] - 1) < 0.05);
		assert_true(r.lo[k] <= TRUTH[k] && TRUTH[k] <= r.hi[k]);
		assert_true(r.se[k] > 0);
		/* the start is close but not the answer: the fit moved */
		assert_true(fabs(r.start[k] / TRUTH[k] - 1) < 0.1);
		assert_true(r.start[k] != r.p[k]);
	}
	assert_true(r.chi2_dof > 0.6 && r.chi2_dof < 1.5); /* sigma was the truth */
	assert_true(r.r2 > 0.99 && r.r2 < 1);
}

/* Coverage: over 300 data sets each 95% interval misses ~5% of the time.
 * A binomial(300, 0.05) count lies in [5, 27] with probability > 0.999.
 * The sigmas given to the fit are 1 N·m, not the noise's 2e-4: only
 * relative weights may matter, the scale comes from the residuals. */
static void test_interval_coverage(void **state)
{
	(void)state;
	struct prng g;
	prng_seed(&g, 77);
	int miss[3] = { 0 };
	double z2[3] = { 0 };
	const int N = 300;
	for (int it = 0; it < N; it++) {
		struct fit_law_point pt[60];
		size_t n = grid(pt, 50, 2e-4, &g, TRUTH);
		for (size_t i = 0; i < n; i++)
			pt[i].sigma_nm = 1;
		struct fit_law_opts o = { .rpm0_rpm = 5, .weighted = true };
		struct fit_law_result r;
		fit_ok(pt, n, &o, &r);
		for (int k = 0; k < 3; k++) {
			miss[k] += TRUTH[k] < r.lo[k] || TRUTH[k] > r.hi[k];
			double z = (r.p[k] - TRUTH[k]) / r.se[k];
			z2[k] += z * z;
		}
	}
	for (int k = 0; k < 3; k++) {
		print_message("  param %d: %d of %d intervals miss, rms z %.3f\n", k, miss[k], N,
			      sqrt(z2[k] / N));
		assert_in_range(miss[k], 5, 27);
		assert_true(fabs(sqrt(z2[k] / N) - 1) < 0.15);
	}
}

static void test_weights(void **state)
{
	(void)state;
	struct fit_law_point pt[60];
	size_t n = grid(pt, 50, 1e-5, NULL, TRUTH);
	/* one plateau 10% off, flagged by its own large sigma */
	pt[7].tob_nm *= 1.10;
	pt[7].sigma_nm = 1e-2;
	struct prng g;
	prng_seed(&g, 5);
	for (size_t i = 0; i < n; i++)
		if (i != 7)
			pt[i].tob_nm += 1e-5 * prng_gauss(&g);
	struct fit_law_opts w = { .rpm0_rpm = 5, .weighted = true }, u = w;
	u.weighted = false;
	struct fit_law_result rw, ru;
	fit_ok(pt, n, &w, &rw);
	fit_ok(pt, n, &u, &ru);
	for (int k = 0; k < 3; k++) {
		double ew = fabs(rw.p[k] - TRUTH[k]), eu = fabs(ru.p[k] - TRUTH[k]);
		print_message("  param %d: weighted error %.2e, unweighted %.2e\n", k, ew, eu);
		assert_true(ew < 0.1 * eu);
		assert_true(rw.lo[k] <= TRUTH[k] && TRUTH[k] <= rw.hi[k]);
	}
	/* a weighted fit without sigmas is refused */
	pt[3].sigma_nm = 0;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_law(pt, n, &w, &rw, NULL, err), -1);
	assert_non_null(strstr(err, "positive sigma"));
}

static void test_smoothing(void **state)
{
	(void)state;
	struct fit_law_point pt[60];
	/* slow plateaus (10..600 RPM) where 1 - exp(-RPM/5) matters (0.865 at 10) */
	size_t n = grid(pt, 10, 1e-6, NULL, TRUTH);
	struct fit_law_opts with = { .rpm0_rpm = 5, .weighted = true };
	struct fit_law_opts without = { .rpm0_rpm = 0, .weighted = true };
	struct fit_law_result a, b;
	fit_ok(pt, n, &with, &a);
	fit_ok(pt, n, &without, &b);
	assert_true(fabs(a.p[FIT_B] - TRUTH[FIT_B]) < 1e-9);
	assert_true(fabs(a.smooth_min - (1 - exp(-2.0))) < 1e-12);
	print_message("  b with the smoothing %.6f, without %.6f\n", a.p[FIT_B], b.p[FIT_B]);
	assert_true(fabs(b.p[FIT_B] - TRUTH[FIT_B]) > 1e-3);
	assert_true(b.lo[FIT_B] > TRUTH[FIT_B] || b.hi[FIT_B] < TRUTH[FIT_B]);
	/* from 50 RPM the factor is >= 0.99995: leaving it out costs < 1e-4 in b */
	n = grid(pt, 50, 1e-6, NULL, TRUTH);
	fit_ok(pt, n, &without, &b);
	assert_true(fabs(b.p[FIT_B] - TRUTH[FIT_B]) < 1e-4);
	/* RPM0 fitted from slow plateaus, started at 2 RPM */
	double t8[FIT_NP] = { 0.07, 0.6, -0.49, 8 };
	n = 0;
	for (int i = 0; i < 4; i++)
		for (int j = 0; j < 10; j++) {
			double F = 25 + 25 * i, R = j < 5 ? 3 + 4 * j : 100 * (j - 4);
			pt[n++] = (struct fit_law_point){ F, R, fit_law_eval(t8, F, R), 1e-6 };
		}
	struct fit_law_opts fr = { .rpm0_rpm = 2, .fit_rpm0 = true, .weighted = true };
	fit_ok(pt, n, &fr, &a);
	assert_int_equal(a.np, 4);
	assert_true(fabs(a.p[FIT_RPM0] - 8) < 1e-6);
	assert_true(a.lo[FIT_RPM0] > 0 && a.lo[FIT_RPM0] <= 8 + 1e-6 && a.hi[FIT_RPM0] >= 8 - 1e-6);
	/* and refused when no plateau is slow enough to show it */
	n = grid(pt, 50, 1e-6, NULL, TRUTH);
	char err[FIT_ERR_MAX];
	fr.rpm0_rpm = 5;
	assert_int_equal(fit_law(pt, n, &fr, &a, NULL, err), -1);
	assert_non_null(strstr(err, "fitting RPM0 needs plateaus near it"));
}

static void test_refusals(void **state)
{
	(void)state;
	struct fit_law_point pt[60];
	struct fit_law_opts o = { .rpm0_rpm = 5, .weighted = false };
	struct fit_law_result r;
	char err[FIT_ERR_MAX];
	size_t n = grid(pt, 50, 1e-6, NULL, TRUTH);
	assert_int_equal(fit_law(pt, 3, &o, &r, NULL, err), -1);
	assert_non_null(strstr(err, "at least 4"));
	for (size_t i = 0; i < n; i++) /* one WOB level only */
		pt[i].wob_n = 50;
	assert_int_equal(fit_law(pt, n, &o, &r, NULL, err), -1);
	assert_non_null(strstr(err, "WOB does not vary"));
	for (size_t i = 0; i < n; i++) /* WOB and speed move together */
		pt[i].wob_n = pt[i].rpm / 5;
	assert_int_equal(fit_law(pt, n, &o, &r, NULL, err), -1);
	assert_non_null(strstr(err, "vary together"));
	n = grid(pt, 50, 1e-6, NULL, TRUTH);
	pt[4].tob_nm = -0.01;
	assert_int_equal(fit_law(pt, n, &o, &r, NULL, err), -1);
	assert_non_null(strstr(err, "must be positive"));
}

int main(void)
{
	gsl_set_error_handler_off();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_noiseless_exact),
		cmocka_unit_test(test_noisy_recovers_and_contains),
		cmocka_unit_test(test_interval_coverage),
		cmocka_unit_test(test_weights),
		cmocka_unit_test(test_smoothing),
		cmocka_unit_test(test_refusals),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
