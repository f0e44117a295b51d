/*
 * test_fit_plateau.c - plateaus for the law fit: the screening rules and
 * their reasons (incomplete, off bottom, near zero speed, wrong sign; the
 * steadiness rule on the bit-speed std, with its floor, a plateau without
 * a std kept unjudged, none judged at speed_tol 0; from a table, a std of
 * fewer than 2 samples unknown and an infinite one unsteady), the
 * weights (standard error of the mean TOB, floored, unweighted when a
 * plateau has no std), and the plateau finder on a synthetic sweep
 * recording: it keeps the steady parts of each step with the right means,
 * drops ramps, guard blocks and a step too short, and refuses times that
 * go backwards.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testutil.h"
#include "tools/rigfit/fit_map.h"
#include "tools/rigfit/fit_plateau.h"
#include "tools/rigfit/fit_segment.h"
#include "tools/rigsim/prng.h"

static struct fit_plateau mk(double wob, double rpm, double tob, bool complete)
{
	struct fit_plateau p = { .wob_n = wob, .omega2_rad_s = rpm * FIT_RAD_S_PER_RPM,
				 .tob_nm = tob, .complete = complete, .kept = true,
				 .tob_std_nm = 5e-4, .n = 2500, .t_begin_s = NAN, .t_end_s = NAN };
	return p;
}

static void test_screen(void **state)
{
	(void)state;
	struct fit_plateau p[] = {
		mk(20, 100, 0.04, true),  mk(20, 100, 0.04, false), mk(0.5, 100, 0.001, true),
		mk(20, 5, 0.05, true),	  mk(20, -100, 0.04, true), mk(20, -100, -0.04, true),
		mk(1.0, 100, 0.01, true),
	};
	const size_t n = sizeof p / sizeof p[0];
	struct fit_screen_opts o = { .wob_min_n = FIT_WOB_MIN_N, .rpm_min = FIT_RPM_MIN };
	assert_int_equal(fit_plateaus_screen(p, n, &o), 2);
	assert_true(p[0].kept && !p[0].why[0]);
	assert_non_null(strstr(p[1].why, "incomplete"));
	assert_string_equal(p[2].why, "off bottom (WOB 0.5 N <= 1 N)");
	assert_string_equal(p[3].why, "near zero speed (5 RPM < 10 RPM)");
	assert_non_null(strstr(p[4].why, "not of the sign of the speed"));
	assert_true(p[5].kept); /* reversed rotation with reversed torque: the law is odd */
	assert_non_null(strstr(p[6].why, "off bottom")); /* at the threshold counts as off */
	struct fit_law_point pt[7];
	bool w;
	const char *why;
	assert_int_equal(fit_plateaus_points(p, n, pt, &w, &why), 2);
	assert_true(w);
	assert_true(pt[1].rpm > 0 && pt[1].tob_nm > 0); /* folded */
	assert_true(fabs(pt[0].sigma_nm - 5e-4 / 50) < 1e-15);
}

/* The steadiness rule: bit-speed std over max(|mean|, 10 RPM) against
 * speed_tol, after the off-bottom and near-zero rules and before the sign;
 * a plateau without a std is kept unjudged; speed_tol 0 judges nothing. */
static void test_screen_steadiness(void **state)
{
	(void)state;
	struct fit_plateau p[] = {
		mk(20, 100, 0.04, true), mk(20, 100, 0.04, true), mk(20, 100, 0.04, true),
		mk(0.5, 100, 0.001, true), mk(20, 100, 0.04, true), mk(20, -100, 0.04, true),
		mk(20, 5, 0.05, true),
	};
	const double w = 100 * FIT_RAD_S_PER_RPM;
	p[0].omega2_std_rad_s = 0.019 * w; /* steady */
	p[1].omega2_std_rad_s = 0.8 * w;   /* stick-slip */
	p[2].omega2_std_rad_s = NAN;       /* no std column */
	p[3].omega2_std_rad_s = 0.8 * w;   /* off bottom first */
	p[4].omega2_std_rad_s = 0.021 * w; /* just above */
	p[5].omega2_std_rad_s = 0.8 * w;   /* unsteady before the wrong sign */
	p[6].omega2_std_rad_s = 0.8 * w;   /* near zero first */
	const size_t n = sizeof p / sizeof p[0];
	struct fit_plateau q[sizeof p / sizeof p[0]];
	memcpy(q, p, sizeof p);
	struct fit_screen_opts o = { .wob_min_n = FIT_WOB_MIN_N, .rpm_min = FIT_RPM_MIN,
				     .speed_tol = FIT_SPEED_TOL };
	assert_int_equal(fit_plateaus_screen(p, n, &o), 2);
	assert_true(p[0].kept && !p[0].unsteady && !p[0].unjudged);
	assert_false(p[1].kept);
	assert_true(p[1].unsteady);
	assert_string_equal(p[1].why, "unsteady: bit speed std 80% of its mean (> 2%)");
	assert_true(p[2].kept && p[2].unjudged);
	assert_false(p[3].unsteady);
	assert_non_null(strstr(p[3].why, "off bottom"));
	assert_true(p[4].unsteady);
	assert_string_equal(p[4].why, "unsteady: bit speed std 2.1% of its mean (> 2%)");
	assert_true(p[5].unsteady);
	assert_false(p[6].unsteady);
	assert_non_null(strstr(p[6].why, "near zero"));
	/* speed_tol 0: nothing judged (a recording's stretches) */
	o.speed_tol = 0;
	assert_int_equal(fit_plateaus_screen(q, n, &o), 4);
	for (size_t i = 0; i < n; i++)
		assert_false(q[i].unsteady || q[i].unjudged);
	/* the floor: below 10 RPM the scatter is taken relative to 10 RPM */
	const double floor = FIT_RPM_MIN * FIT_RAD_S_PER_RPM;
	assert_true(fabs(fit_speed_rel_std(0.5 * floor, 0.01 * floor) - 0.01) < 1e-12);
	assert_true(fabs(fit_speed_rel_std(-2 * floor, 0.01 * floor) - 0.005) < 1e-12);
}

/* From a table: the std of a plateau with fewer than 2 bit-speed samples
 * (the writers put 0 there) is unknown, so the plateau is unjudged, never
 * "perfectly steady"; an infinite std is unsteady, not unjudged. */
static void test_table_speed_std_of_few_samples(void **state)
{
	(void)state;
	const double wob[] = { 20, 20, 20, 20 }, w2[] = { 10.47, 10.47, 10.47, 10.47 },
		     tob[] = { 0.04, 0.04, 0.04, 0.04 }, std[] = { 0, 0.1, INFINITY, 0.1 },
		     n2[] = { 1, 50, 50, 0 };
	const int line[] = { 2, 3, 4, 5 };
	struct fit_plateau_cols c = { .wob = wob, .omega2 = w2, .tob = tob, .omega2_std = std,
				      .n_omega2 = n2 };
	struct fit_plateau *p = NULL;
	assert_int_equal(fit_plateaus_from_table(&c, line, 4, &p), 0);
	assert_true(isnan(p[0].omega2_std_rad_s));
	assert_true(isnan(p[3].omega2_std_rad_s));
	struct fit_screen_opts o = { .wob_min_n = FIT_WOB_MIN_N, .rpm_min = FIT_RPM_MIN,
				     .speed_tol = FIT_SPEED_TOL };
	assert_int_equal(fit_plateaus_screen(p, 4, &o), 3);
	assert_true(p[0].kept && p[0].unjudged);
	assert_true(p[1].kept && !p[1].unjudged && !p[1].unsteady); /* 0.1 / 10.47: 0.96% */
	assert_true(!p[2].kept && p[2].unsteady);
	assert_true(p[3].kept && p[3].unjudged);
	free(p);
	/* without the count column the std is taken as written */
	c.n_omega2 = NULL;
	assert_int_equal(fit_plateaus_from_table(&c, line, 4, &p), 0);
	assert_true(p[0].omega2_std_rad_s == 0);
	free(p);
}

static void test_weights_floor_and_fallback(void **state)
{
	(void)state;
	struct fit_plateau p[5];
	for (int i = 0; i < 5; i++)
		p[i] = mk(20 + 10 * i, 100, 0.04, true);
	p[2].tob_std_nm = 1e-9; /* a quantised, noise-free plateau */
	struct fit_law_point pt[5];
	bool w;
	const char *why;
	assert_int_equal(fit_plateaus_points(p, 5, pt, &w, &why), 5);
	assert_true(w);
	assert_true(fabs(pt[2].sigma_nm - 0.1 * 1e-5) < 1e-15); /* a tenth of the median */
	p[3].n = 0; /* a table without n_load */
	fit_plateaus_points(p, 5, pt, &w, &why);
	assert_false(w);
	assert_string_equal(why, "a plateau has no sample count (n_load)");
	p[3].n = 100;
	p[3].tob_std_nm = NAN;
	fit_plateaus_points(p, 5, pt, &w, &why);
	assert_false(w);
	assert_string_equal(why, "a plateau has no positive TOB standard deviation");
}

/* A sweep recording at 100 Hz: steps of (rpm, wob, seconds) joined by
 * 1 s linear ramps, with sensor noise. */
struct rec {
	double *t, *w, *f, *tau;
	int *line;
	size_t n;
};

static const double STEPS[][3] = {
	{ 100, 20, 6 }, { 200, 20, 6 }, { 300, 20, 1.5 }, { 300, 60, 6 }, { 150, 0, 6 },
};
#define NSTEPS (sizeof STEPS / sizeof STEPS[0])

static void record(struct rec *r)
{
	size_t cap = 5000;
	r->t = malloc(cap * sizeof(double));
	r->w = malloc(cap * sizeof(double));
	r->f = malloc(cap * sizeof(double));
	r->tau = malloc(cap * sizeof(double));
	r->line = malloc(cap * sizeof(int));
	assert_true(r->t && r->w && r->f && r->tau && r->line);
	struct prng g;
	prng_seed(&g, 3);
	r->n = 0;
	double t = 0;
	for (size_t s = 0; s < NSTEPS; s++) {
		double ramp = s ? 1.0 : 0.0;
		for (double u = 0; u < ramp + STEPS[s][2] - 1e-9; u += 0.01) {
			double a = ramp > 0 && u < ramp ? u / ramp : 1;
			double rpm = s ? STEPS[s - 1][0] + a * (STEPS[s][0] - STEPS[s - 1][0]) : STEPS[0][0];
			double wob = s ? STEPS[s - 1][1] + a * (STEPS[s][1] - STEPS[s - 1][1]) : STEPS[0][1];
			assert_true(r->n < cap);
			r->t[r->n] = t;
			r->w[r->n] = rpm * FIT_RAD_S_PER_RPM + 0.01 * prng_gauss(&g);
			r->f[r->n] = wob + 0.05 * prng_gauss(&g);
			r->tau[r->n] = (wob > 0 ? 0.07 * pow(wob, 0.6) * pow(rpm, -0.49) : 0) +
				       5e-4 * prng_gauss(&g);
			r->line[r->n] = (int)r->n + 3;
			r->n++;
			t += 0.01;
		}
	}
}

static void test_segment(void **state)
{
	(void)state;
	struct rec r;
	record(&r);
	struct fit_seg_in in = { r.t, r.w, r.f, r.tau, r.line, r.n, "synthetic.csv" };
	struct fit_seg_opts o = FIT_SEG_DEFAULTS;
	struct fit_plateau *p;
	size_t n;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_segment(&in, &o, &p, &n, err), 0);
	size_t kept = 0, ramps = 0, guards = 0, shorts = 0;
	double prev_end = -1;
	for (size_t i = 0; i < n; i++) {
		print_message("  %7.2f-%7.2f s %s %6.1f RPM %5.1f N  %s\n", p[i].t_begin_s,
			      p[i].t_end_s, p[i].kept ? "kept   " : "dropped",
			      p[i].omega2_rad_s / FIT_RAD_S_PER_RPM, p[i].wob_n, p[i].why);
		assert_true(p[i].t_begin_s > prev_end); /* in time order, no overlap */
		prev_end = p[i].t_end_s;
		if (p[i].kept) {
			/* the means are those of a step */
			size_t s = kept < 2 ? kept : kept + 1;
			assert_true(s < NSTEPS);
			assert_true(fabs(p[i].omega2_rad_s / FIT_RAD_S_PER_RPM - STEPS[s][0]) < 0.5);
			assert_true(fabs(p[i].wob_n - STEPS[s][1]) < 0.05);
			/* at least the step minus a guard block each side and block rounding */
			assert_true(p[i].t_end_s - p[i].t_begin_s > STEPS[s][2] - 2.1);
			kept++;
		}
		ramps += strstr(p[i].why, "unsteady") != NULL;
		guards += strstr(p[i].why, "guard") != NULL;
		shorts += strstr(p[i].why, "only") != NULL;
	}
	assert_int_equal(kept, 4);  /* the 1.5 s step is too short */
	assert_true(ramps >= 3);
	assert_true(shorts + guards >= 1);
	/* the off-bottom step passes the finder and is then screened out */
	struct fit_screen_opts so = { .wob_min_n = FIT_WOB_MIN_N, .rpm_min = FIT_RPM_MIN };
	assert_int_equal(fit_plateaus_screen(p, n, &so), 3);
	free(p);
	/* times that go backwards */
	r.t[100] = r.t[98];
	assert_int_equal(fit_segment(&in, &o, &p, &n, err), -1);
	assert_string_equal(err, "synthetic.csv:103: column t_s: 0.98 is not after the previous "
				 "row's 0.99");
	/* a block too short for the sampling */
	r.t[100] = 1.0;
	o.block_s = 0.02;
	assert_int_equal(fit_segment(&in, &o, &p, &n, err), -1);
	assert_non_null(strstr(err, "fewer than 5 rows"));
	free(r.t);
	free(r.w);
	free(r.f);
	free(r.tau);
	free(r.line);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_screen),
		cmocka_unit_test(test_screen_steadiness),
		cmocka_unit_test(test_table_speed_std_of_few_samples),
		cmocka_unit_test(test_weights_floor_and_fallback),
		cmocka_unit_test(test_segment),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
