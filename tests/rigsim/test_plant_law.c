/*
 * test_plant_law.c - the plant's pure functions against closed forms: the
 * rock-bit law (odd, zero off bottom, its breakaway peak, its derivatives),
 * the linearisation at the default points (PHYSICS.md's poles, the unit
 * trap, the stability boundary near 236 RPM, the end stop in the stiffness)
 * and the PRNG against the xoshiro256** reference vectors.
 */
#include <math.h>
#include <string.h>

#include "tests/rigsim/plant_fixture.h"
#include "tests/testutil.h"
#include "tools/rigsim/plant_bit.h"
#include "tools/rigsim/plant_linear.h"
#include "tools/rigsim/prng.h"

static struct plant_params P;

static int setup(void **state)
{
	(void)state;
	pf_params(&P);
	return 0;
}

static void assert_rel(double got, double want, double tol)
{
	if (!(fabs(got - want) <= tol * fabs(want))) {
		print_error("got %.12g, want %.12g (rel. error %.3g > %.3g)\n", got, want,
			    fabs(got - want) / fabs(want), tol);
		fail();
	}
}

static void test_law_values(void **state)
{
	(void)state;
	const double rpms[] = { 0.01, 0.5, 1, 5, 6.45, 50, 100, 236, 300, 600 };
	const double wobs[] = { 1, 10, 50, 100 };
	for (size_t i = 0; i < sizeof rpms / sizeof rpms[0]; i++)
		for (size_t j = 0; j < sizeof wobs / sizeof wobs[0]; j++) {
			const double want = pf_law_nm(0.07, 0.6, -0.49, 5, wobs[j], rpms[i]);
			const double got = plant_bit_torque_nm(&P.rock, wobs[j], rpms[i] * PF_RAD_S_PER_RPM);
			assert_rel(got, want, 1e-12);
			/* odd in speed */
			const double neg = plant_bit_torque_nm(&P.rock, wobs[j], -rpms[i] * PF_RAD_S_PER_RPM);
			assert_true(neg == -got);
		}
	/* PHYSICS.md: 0.01-0.16 N·m over 10-100 N and 50-600 RPM */
	const double lo = plant_bit_torque_nm(&P.rock, 10, 600 * PF_RAD_S_PER_RPM);
	const double hi = plant_bit_torque_nm(&P.rock, 100, 50 * PF_RAD_S_PER_RPM);
	assert_true(lo > 0.0095 && lo < 0.0126); /* 0.0121 */
	assert_true(hi > 0.152 && hi < 0.168); /* 0.1634 */
}

static void test_law_zero(void **state)
{
	(void)state;
	assert_true(plant_bit_torque_nm(&P.rock, 50, 0.0) == 0.0);
	assert_true(plant_bit_torque_nm(&P.rock, 0.0, 10.0) == 0.0);
	assert_true(plant_bit_torque_nm(&P.rock, -20.0, 10.0) == 0.0);
	assert_true(plant_bit_torque_nm(&P.rock, -20.0, -10.0) == 0.0);
	/* continuous through zero speed: ~|RPM|^(1+b)/RPM0 */
	const double w = 1e-9 * PF_RAD_S_PER_RPM;
	const double t = plant_bit_torque_nm(&P.rock, 50, w);
	assert_true(isfinite(t) && t > 0.0 && t < 1e-5);
	assert_rel(t, 0.07 * pow(50, 0.6) * pow(1e-9, 0.51) / 5.0, 1e-6);
}

static void test_breakaway(void **state)
{
	(void)state;
	double at;
	const double peak = plant_bit_breakaway_nm(&P.rock, 50, &at);
	/* PHYSICS.md: max of x^b (1 - e^-x) is 0.640 at x = 1.29, b = -0.49 */
	assert_rel(at / 5.0, 1.29, 0.01);
	assert_rel(peak / (0.07 * pow(50, 0.6) * pow(5, -0.49)), 0.640, 0.002);
	/* it is a maximum */
	assert_true(plant_bit_torque_nm(&P.rock, 50, 0.9 * at * PF_RAD_S_PER_RPM) < peak);
	assert_true(plant_bit_torque_nm(&P.rock, 50, 1.1 * at * PF_RAD_S_PER_RPM) < peak);
}

static void test_partials(void **state)
{
	(void)state;
	const double rpms[] = { 2, 5, 20, 100, 300 };
	for (size_t i = 0; i < sizeof rpms / sizeof rpms[0]; i++) {
		struct plant_bit_partials bp;
		const double w = rpms[i] * PF_RAD_S_PER_RPM;
		assert_int_equal(plant_bit_partials(&P.rock, 50, w, &bp), 0);
		const double hf = 1e-4, hr = 1e-5 * rpms[i];
		const double dF = (pf_law_nm(0.07, 0.6, -0.49, 5, 50 + hf, rpms[i]) -
				   pf_law_nm(0.07, 0.6, -0.49, 5, 50 - hf, rpms[i])) / (2 * hf);
		const double dR = (pf_law_nm(0.07, 0.6, -0.49, 5, 50, rpms[i] + hr) -
				   pf_law_nm(0.07, 0.6, -0.49, 5, 50, rpms[i] - hr)) / (2 * hr);
		assert_rel(bp.dtau_dwob_nm_n, dF, 1e-6);
		assert_rel(bp.dtau_drpm_nm_rpm, dR, 1e-5);
		assert_rel(bp.dtau_domega_nms_rad, dR * 60.0 / (2 * M_PI), 1e-5);
	}
	struct plant_bit_partials bp;
	assert_int_equal(plant_bit_partials(&P.rock, 0.0, 10.0, &bp), -1);
	assert_int_equal(plant_bit_partials(&P.rock, 50, 0.0, &bp), -1);
}

static void test_linear_default(void **state)
{
	(void)state;
	struct plant_linear L;
	assert_int_equal(plant_linearise(&P.rig, &P.rock, 50, 100, &L), 0);
	/* closed forms of PHYSICS.md (smoothing is 1 - 2e-9 at 100 RPM) */
	const double tau0 = 0.07 * pow(50, 0.6) * pow(100, -0.49);
	assert_rel(L.tau0_nm, tau0, 1e-8);
	assert_rel(L.a1_nm_n, 0.6 * tau0 / 50, 1e-8);
	assert_rel(L.a2_nm_rpm, -0.49 * tau0 / 100, 1e-6);
	/* the unit trap: a2 in SI is 9.55 times the per-RPM number */
	assert_rel(L.a2_nms_rad, L.a2_nm_rpm * 60 / (2 * M_PI), 1e-12);
	assert_rel(L.a2_nms_rad, -0.49 * tau0 / (100 * PF_RAD_S_PER_RPM), 1e-6);
	assert_rel(L.d_nms_rad, -2.6e-3, 0.01);
	assert_false(L.stable);
	assert_false(L.on_stop);
	assert_rel(L.windup0_rad, tau0 / 0.1772, 1e-8);
	/* PHYSICS.md: poles near +0.12 ± 4.0j */
	const double re = -L.d_nms_rad / (2 * 0.011);
	const double im = sqrt(0.1772 / 0.011 - re * re);
	assert_rel(L.pole[0].re_s, re, 1e-12);
	assert_rel(L.pole[0].im_rad_s, im, 1e-12);
	assert_rel(L.pole[1].im_rad_s, -im, 1e-12);
	assert_true(fabs(L.pole[0].re_s - 0.12) < 0.005);
	assert_true(fabs(L.pole[0].im_rad_s - 4.0) < 0.05);
	assert_rel(L.sigma_s, re, 1e-12);
	assert_rel(L.growth_time_s, 1.0 / re, 1e-12);
	assert_rel(L.wn_rad_s, sqrt(0.1772 / 0.011), 1e-12);
	assert_rel(L.zeta, L.d_nms_rad / (2 * sqrt(0.1772 * 0.011)), 1e-12);
	/* G_p = -a1 s / (J2 s^2 + D s + k_t) */
	assert_rel(L.gp_num[0], -L.a1_nm_n, 0);
	assert_true(L.gp_num[1] == 0.0);
	assert_true(L.gp_den[0] == 0.011 && L.gp_den[1] == L.d_nms_rad && L.gp_den[2] == 0.1772);
	print_message("    linearised at 50 N, 100 RPM: tau0 %.5f N·m, a1 %.4e N·m/N, "
		      "a2 %.4e N·m/RPM = %.4e N·m·s/rad, D %.4e, poles %.4f ± %.4fj 1/s, "
		      "zeta %.4f, growth time %.2f s\n",
		      L.tau0_nm, L.a1_nm_n, L.a2_nm_rpm, L.a2_nms_rad, L.d_nms_rad, L.pole[0].re_s,
		      L.pole[0].im_rad_s, L.zeta, L.growth_time_s);
}

static void test_linear_boundary(void **state)
{
	(void)state;
	struct plant_linear L;
	assert_int_equal(plant_linearise(&P.rig, &P.rock, 50, 300, &L), 0);
	assert_true(L.stable);
	assert_true(L.sigma_s < 0 && L.growth_time_s < 0);
	/* boundary: a2_SI + c2 = 0, i.e. RPM^(1+b) = -b mu F^a (60/2π) / c2 */
	const double rpm_b = pow(0.49 * 0.07 * pow(50, 0.6) * 60 / (2 * M_PI) / 0.001, 1 / 1.49);
	assert_rel(rpm_b, 236, 0.005);
	assert_int_equal(plant_linearise(&P.rig, &P.rock, 50, rpm_b * 0.999, &L), 0);
	assert_false(L.stable);
	assert_int_equal(plant_linearise(&P.rig, &P.rock, 50, rpm_b * 1.001, &L), 0);
	assert_true(L.stable);
	print_message("    stability boundary at 50 N: %.1f RPM\n", rpm_b);
	/* off bottom / zero speed: refused */
	assert_int_equal(plant_linearise(&P.rig, &P.rock, 0.0, 100, &L), -1);
	assert_int_equal(plant_linearise(&P.rig, &P.rock, 50, 0.0, &L), -1);
}

static void test_linear_on_stop(void **state)
{
	(void)state;
	/* 500 N at 30 RPM: tau0 / k_t is beyond 120°, the stop carries the rest */
	struct plant_linear L;
	assert_int_equal(plant_linearise(&P.rig, &P.rock, 500, 30, &L), 0);
	const double tau0 = pf_law_nm(0.07, 0.6, -0.49, 5, 500, 30);
	assert_true(tau0 / 0.1772 > 2 * M_PI / 3);
	assert_true(L.on_stop);
	assert_rel(L.k_nm_rad, 0.1772 + 1000, 1e-12);
	assert_rel(L.windup0_rad, 2 * M_PI / 3 + (tau0 - 0.1772 * 2 * M_PI / 3) / 1000.1772, 1e-9);
	assert_true(L.stable);
}

static void test_quadratic_real(void **state)
{
	(void)state;
	struct plant_pole p[2];
	plant_quadratic_poles(1.0, 3.0, 2.0, p); /* (s+1)(s+2) */
	assert_rel(p[0].re_s, -1.0, 1e-15);
	assert_rel(p[1].re_s, -2.0, 1e-15);
	assert_true(p[0].im_rad_s == 0.0 && p[1].im_rad_s == 0.0);
	plant_quadratic_poles(1.0, -1e8, 1.0, p); /* no cancellation */
	assert_rel(p[0].re_s, 1e8, 1e-12);
	assert_rel(p[1].re_s, 1e-8, 1e-12);
}

static void test_prng_reference(void **state)
{
	(void)state;
	/* xoshiro256** from state {1, 2, 3, 4}: the reference implementation's outputs */
	static const uint64_t want[] = {
		11520u, 0u, 1509978240u, 1215971899390074240u, 1216172134540287360u,
		607988272756665600u, 16172922978634559625u, 8476171486693032832u,
		10595114339597558777u, 2904607092377533576u,
	};
	struct prng g;
	const uint64_t s[4] = { 1, 2, 3, 4 };
	prng_set_state(&g, s);
	for (size_t i = 0; i < sizeof want / sizeof want[0]; i++)
		assert_true(prng_next(&g) == want[i]);
	/* jump from {0, 0, 0, 1} (the xoshiro256 family shares its linear engine) */
	const uint64_t s1[4] = { 0, 0, 0, 1 };
	prng_set_state(&g, s1);
	prng_jump(&g);
	assert_true(g.s[0] == UINT64_C(0x934D05E8B2076310));
	assert_true(g.s[1] == UINT64_C(0xEABDD0BF76A1BE51));
	assert_true(g.s[2] == UINT64_C(0x75DD6A992ACCB1E8));
	assert_true(g.s[3] == UINT64_C(0xC660C602A7330187));
}

static void test_prng_gauss(void **state)
{
	(void)state;
	struct prng g;
	prng_seed(&g, 42);
	const int n = 200000;
	double s = 0, ss = 0, s4 = 0;
	for (int i = 0; i < n; i++) {
		const double u = prng_uniform_pos(&g);
		assert_true(u > 0.0 && u <= 1.0);
	}
	for (int i = 0; i < n; i++) {
		const double z = prng_gauss(&g);
		s += z;
		ss += z * z;
		s4 += z * z * z * z;
	}
	const double mean = s / n, var = ss / n - mean * mean;
	assert_true(fabs(mean) < 0.01);     /* 4.5 sigma of the mean */
	assert_true(fabs(var - 1.0) < 0.015);
	assert_true(fabs(s4 / n - 3.0) < 0.1); /* Gaussian kurtosis */
	/* seeding is a function of the seed only */
	struct prng a, b;
	prng_seed(&a, 7);
	prng_seed(&b, 7);
	for (int i = 0; i < 100; i++)
		assert_true(prng_next(&a) == prng_next(&b));
	prng_seed(&b, 8);
	assert_true(prng_next(&a) != prng_next(&b));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_law_values),
		cmocka_unit_test(test_law_zero),
		cmocka_unit_test(test_breakaway),
		cmocka_unit_test(test_partials),
		cmocka_unit_test(test_linear_default),
		cmocka_unit_test(test_linear_boundary),
		cmocka_unit_test(test_linear_on_stop),
		cmocka_unit_test(test_quadratic_real),
		cmocka_unit_test(test_prng_reference),
		cmocka_unit_test(test_prng_gauss),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, setup, NULL);
}
