/*
 * test_tune_margins.c - gain, phase and delay margins against textbook
 * values (the numerics acceptance), through the code path of
 * `rigtune margins`: tune_tf_from_strings() then tune_margins_compute().
 *
 *   24/((s+1)(s+2)(s+3))            GM 2.50 at 3.32 rad/s, PM 35.4° at 2.06 rad/s
 *   the same with a 0.1 s delay     PM 23.6° at 2.06 rad/s
 *   1/(s^3 + 2 s^2 + s)             GM 2.00 at 1.00 rad/s, PM 21.4° at 0.68 rad/s
 *
 * Closed forms are used where they exist (phase crossover of the first at
 * w = sqrt(11), GM = 60/24; of the third at w = 1, GM = 2), so the checks
 * are tighter than the quoted digits. Also: an open-loop-unstable loop
 * (a gain that may only fall so far), an unstable closed loop, parsing.
 */
#include <math.h>
#include <string.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_margins.h"

static void margins_of(const char *num, const char *den, double delay, struct tune_margins *m)
{
	struct tune_tf tf;
	char err[TUNE_ERR_MAX];
	tf_make(&tf, num, den, delay);
	if (tune_margins_compute(&tf, m, err) < 0) {
		print_error("margins: %s\n", err);
		fail();
	}
}

/* The phase where |L| = 1 for 24/((s+1)(s+2)(s+3)), from the closed form. */
static double pm_third_order(double w)
{
	return 180.0 - (atan(w) + atan(w / 2) + atan(w / 3)) * 180.0 / M_PI;
}

static void test_third_order(void **state)
{
	(void)state;
	struct tune_margins m;
	margins_of("24", "1 6 11 6", 0.0, &m);
	assert_true(m.stable);
	assert_int_equal(m.ny.p_rhp, 0);
	tf_close(m.gm, 2.5, 1e-9, "GM");
	tf_close(m.w_gm_rad_s, sqrt(11.0), 1e-9, "GM frequency");
	tf_close(round(m.gm * 100) / 100, 2.50, 0, "GM to the quoted digits");
	tf_close(round(m.w_gm_rad_s * 100) / 100, 3.32, 1e-12, "w_GM to the quoted digits");
	tf_close(m.pm_deg, 35.4, 0.05, "PM");
	tf_close(m.w_pm_rad_s, 2.06, 0.005, "PM frequency");
	/* |L(j w_pm)| = 1 exactly, and the PM is the phase there */
	const double w = m.w_pm_rad_s;
	tf_close(24.0 / sqrt((w * w + 1) * (w * w + 4) * (w * w + 9)), 1.0, 1e-10, "|L| at w_pm");
	tf_close(m.pm_deg, pm_third_order(w), 1e-8, "PM against the closed form");
	assert_true(isinf(m.gm_down)); /* stable open loop: no lower limit */
	tf_close(m.dm_s, m.pm_deg * M_PI / 180.0 / w, 1e-12, "delay margin = PM / w");
}

static void test_third_order_delay(void **state)
{
	(void)state;
	struct tune_margins m0, m;
	margins_of("24", "1 6 11 6", 0.0, &m0);
	margins_of("24", "1 6 11 6", 0.1, &m);
	assert_true(m.stable);
	tf_close(m.pm_deg, 23.6, 0.05, "PM with 0.1 s");
	tf_close(m.w_pm_rad_s, 2.06, 0.005, "PM frequency with 0.1 s");
	/* a delay leaves |L| and the crossover alone and takes w t of phase */
	tf_close(m.w_pm_rad_s, m0.w_pm_rad_s, 1e-9, "crossover unchanged");
	tf_close(m.pm_deg, m0.pm_deg - 0.1 * m0.w_pm_rad_s * 180.0 / M_PI, 1e-8, "PM - w t");
	/* and its delay margin is the undelayed one less 0.1 s */
	tf_close(m.dm_s, m0.dm_s - 0.1, 1e-9, "delay margin");
	assert_true(m.gm < m0.gm); /* the phase crossover moves down */
}

static void test_integrator(void **state)
{
	(void)state;
	struct tune_margins m;
	margins_of("1", "1 2 1 0", 0.0, &m); /* 1/(s (s+1)^2): pole at s = 0 */
	assert_int_equal(m.ny.p_axis, 1);
	assert_int_equal(m.ny.p_rhp, 0);
	assert_true(m.stable);
	tf_close(m.gm, 2.0, 1e-9, "GM");
	tf_close(m.w_gm_rad_s, 1.0, 1e-9, "GM frequency");
	tf_close(m.pm_deg, 21.4, 0.05, "PM");
	tf_close(m.w_pm_rad_s, 0.68, 0.005, "PM frequency");
	const double w = m.w_pm_rad_s;
	tf_close(w * (1 + w * w), 1.0, 1e-10, "|L| = 1 at w_pm");
}

static void test_unstable_open_loop(void **state)
{
	(void)state;
	/* 2/(s - 1): stable closed loop (s + 1), needs gain above 1/2 */
	struct tune_margins m;
	margins_of("2", "1 -1", 0.0, &m);
	assert_int_equal(m.ny.p_rhp, 1);
	assert_int_equal(m.ny.n_cw, -1);
	assert_true(m.stable);
	assert_true(isinf(m.gm_up));
	tf_close(m.gm_down, 2.0, 1e-12, "the gain may fall by 2");
	tf_close(m.gm, 2.0, 1e-12, "GM is the lower one");
	tf_close(m.pm_deg, 60.0, 1e-9, "PM (crossover at sqrt 3)");
}

static void test_unstable_closed_loop(void **state)
{
	(void)state;
	/* 100/((s+1)(s+2)(s+3)) is beyond its critical gain of 60 */
	struct tune_margins m;
	margins_of("100", "1 6 11 6", 0.0, &m);
	assert_false(m.stable);
	assert_int_equal(m.ny.z_rhp, 2);
	tf_close(m.gm_down, 100.0 / 60.0, 1e-9, "gain must fall by 100/60");
	assert_true(m.pm_deg < 0);
	assert_true(isnan(m.dm_s));
}

static void test_parse(void **state)
{
	(void)state;
	struct tune_tf tf;
	char err[TUNE_ERR_MAX];
	assert_int_equal(tune_tf_from_strings("0 0 24", "1, 6,\t11 6", 0.0, &tf, err), 0);
	assert_int_equal(tf.num.deg, 0);
	tf_close(tf.num.c[0], 24, 0, "leading zeros dropped");
	assert_int_equal(tf.den.deg, 3);
	assert_int_equal(tune_tf_from_strings("1 x", "1", 0, &tf, err), -1);
	assert_non_null(strstr(err, "--num"));
	assert_int_equal(tune_tf_from_strings("1", "", 0, &tf, err), -1);
	assert_int_equal(tune_tf_from_strings("1", "0", 0, &tf, err), -1);
	assert_int_equal(tune_tf_from_strings("1 0", "1", 0.5, &tf, err), -1); /* improper */
	assert_non_null(strstr(err, "strictly proper"));
	assert_int_equal(tune_tf_from_strings("1", "1 1", -1, &tf, err), -1);
	assert_int_equal(tune_tf_from_strings("1", "1 inf", 0, &tf, err), -1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_third_order),
		cmocka_unit_test(test_third_order_delay),
		cmocka_unit_test(test_integrator),
		cmocka_unit_test(test_unstable_open_loop),
		cmocka_unit_test(test_unstable_closed_loop),
		cmocka_unit_test(test_parse),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
