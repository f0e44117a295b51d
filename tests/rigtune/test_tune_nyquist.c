/*
 * test_tune_nyquist.c - the Nyquist count (Z = N + P) on loops whose
 * closed-loop pole count is known in closed form: open-loop unstable
 * first and second order systems, poles on the axis (at 0 and at +-j),
 * a loop with a delay whose critical gain is known, and negative gains.
 */
#include <math.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_nyquist.h"

static struct tune_nyquist count(const char *num, const char *den, double delay, double k)
{
	struct tune_tf tf;
	struct tune_nyquist ny;
	char err[TUNE_ERR_MAX];
	tf_make(&tf, num, den, delay);
	if (tune_nyquist_count(&tf, k, &ny, err) < 0) {
		print_error("nyquist: %s\n", err);
		fail();
	}
	return ny;
}

static void expect(const char *num, const char *den, double delay, double k, int p, int z)
{
	const struct tune_nyquist ny = count(num, den, delay, k);
	if (ny.marginal || ny.p_rhp != p || ny.z_rhp != z) {
		print_error(
			"%s / %s, delay %g, k %g: P %d Z %d N %.4f marginal %d; want P %d Z %d\n",
			num, den, delay, k, ny.p_rhp, ny.z_rhp, ny.winding, ny.marginal, p, z);
		fail();
	}
	assert_int_equal(ny.z_rhp, ny.n_cw + ny.p_rhp);
}

static void test_unstable_first_order(void **state)
{
	(void)state;
	/* k/(s - 1): closed loop s - 1 + k */
	expect("1", "1 -1", 0, 2.0, 1, 0);  /* one counter-clockwise encirclement */
	expect("1", "1 -1", 0, 0.5, 1, 1);  /* too little gain */
	expect("1", "1 -1", 0, -1.0, 1, 1); /* wrong sign */
	expect("1", "1 -1", 0, 0.0, 1, 1);  /* the open loop */
	assert_int_equal(count("1", "1 -1", 0, 2.0).n_cw, -1);
}

static void test_unstable_second_order(void **state)
{
	(void)state;
	/* (s + 3)/((s - 1)(s - 2)) = (s+3)/(s^2 - 3s + 2): closed loop
	 * s^2 + (k - 3) s + 2 + 3k: stable iff k > 3 */
	expect("1 3", "1 -3 2", 0, 4.0, 2, 0);
	expect("1 3", "1 -3 2", 0, 2.0, 2, 2);
	/* the rig's kind: unstable oscillatory pair, zero at s = 0:
	 * -s/(s^2 - 0.2 s + 16) with k: s^2 + (-0.2 - k) s + 16 */
	expect("-1 0", "1 -0.2 16", 0, -1.0, 2, 0);
	expect("-1 0", "1 -0.2 16", 0, 1.0, 2, 2);
	expect("-1 0", "1 -0.2 16", 0, -0.1, 2, 2);
}

static void test_stable_open_loops(void **state)
{
	(void)state;
	/* 24/((s+1)(s+2)(s+3)): critical gain 2.5 */
	expect("24", "1 6 11 6", 0, 1.0, 0, 0);
	expect("24", "1 6 11 6", 0, 2.4, 0, 0);
	expect("24", "1 6 11 6", 0, 2.6, 0, 2);
	/* negative gain: closed loop den - 24 k' has a real root in the RHP
	 * once 24 k' > 6, i.e. k < -0.25 */
	expect("24", "1 6 11 6", 0, -0.2, 0, 0);
	expect("24", "1 6 11 6", 0, -0.3, 0, 1);
}

static void test_axis_poles(void **state)
{
	(void)state;
	/* 1/(s (s+1)^2), pole at 0 (indented, not counted): critical gain 2 */
	expect("1", "1 2 1 0", 0, 1.0, 0, 0);
	expect("1", "1 2 1 0", 0, 3.0, 0, 2);
	assert_int_equal(count("1", "1 2 1 0", 0, 1.0).p_axis, 1);
	/* (s + 1)/(s^2 + 1), poles at +-j: closed loop s^2 + k s + 1 + k */
	expect("1 1", "1 0 1", 0, 0.5, 0, 0);
	expect("1 1", "1 0 1", 0, -0.5, 0, 2);
	assert_int_equal(count("1 1", "1 0 1", 0, 0.5).p_axis, 1);
	/* double integrator with lead: (s + 1)/s^2: closed loop s^2 + k s + k */
	expect("1 1", "1 0 0", 0, 1.0, 0, 0);
	expect("1 1", "1 0 0", 0, -1.0, 0, 1);
}

static void test_delay(void **state)
{
	(void)state;
	/* k e^(-s)/(s + 1): the phase reaches -180 deg where w + atan w = pi,
	 * and the critical gain is sqrt(1 + w^2) */
	double w = 2.0;
	for (int i = 0; i < 60; i++)
		w -= (w + atan(w) - M_PI) / (1 + 1 / (1 + w * w));
	const double kc = sqrt(1 + w * w);
	expect("1", "1 1", 1.0, 0.98 * kc, 0, 0);
	expect("1", "1 1", 1.0, 1.02 * kc, 0, 2);
	/* the same with an unstable pole: e^(-0.2 s)/(s - 1) is stabilised by
	 * gains between 1 and a finite upper limit */
	expect("1", "1 -1", 0.2, 1.5, 1, 0);
	expect("1", "1 -1", 0.2, 0.9, 1, 1);
	expect("1", "1 -1", 0.2, 10.0, 1, 2); /* beyond the upper limit, ~7.2 */
	/* on the boundary itself the count is marginal, never a verdict */
	const struct tune_nyquist ny = count("1", "1 1", 1.0, kc);
	assert_true(ny.marginal || ny.z_rhp != 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_unstable_first_order),
		cmocka_unit_test(test_unstable_second_order),
		cmocka_unit_test(test_stable_open_loops),
		cmocka_unit_test(test_axis_poles),
		cmocka_unit_test(test_delay),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
