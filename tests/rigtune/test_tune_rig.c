/*
 * test_tune_rig.c - the rig loop: the linearisation figures at the default
 * point (PHYSICS.md: poles near +0.118 +- 4.01j, a2_SI + c2 ~ -2.6e-3), the
 * WOB loop closed (both poles at -10 rad/s with the default PI), the sign
 * convention (1 + L = 0 is PHYSICS.md's characteristic equation), and the
 * undelayed stability conditions through the Nyquist count.
 */
#include <complex.h>
#include <math.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_nyquist.h"
#include "tools/rigtune/tune_pade.h"

static void test_linearisation(void **state)
{
	(void)state;
	struct tune_rig rig;
	tf_rig(&rig, 0, 0, 0, 50, 100);
	const struct plant_linear *l = &rig.lin;
	/* tau0 = mu F^a RPM^b (the smoothing's e^-20 is below 1e-8) */
	const double tau0 = 0.07 * pow(50, 0.6) * pow(100, -0.49);
	tf_close(l->tau0_nm, tau0, 1e-8 * tau0, "tau0");
	tf_close(l->a1_nm_n, 0.6 * tau0 / 50, 1e-9, "a1 = a tau0 / F0");
	tf_close(l->a2_nm_rpm, -0.49 * tau0 / 100, 1e-9, "a2 per RPM");
	tf_close(l->a2_nms_rad, l->a2_nm_rpm * 60 / (2 * M_PI), 1e-12, "a2 SI");
	tf_close(l->d_nms_rad, -2.6e-3, 0.05e-3, "a2_SI + c2");
	tf_close(l->pole[0].re_s, 0.118, 0.001, "growth rate");
	tf_close(fabs(l->pole[0].im_rad_s), 4.01, 0.005, "frequency");
	assert_false(l->stable);
	/* at 300 RPM the point is stable (PHYSICS.md) */
	tf_rig(&rig, 0, 0, 0, 50, 300);
	assert_true(rig.lin.stable);
}

static void test_wob_loop(void **state)
{
	(void)state;
	struct tune_rig rig;
	struct tune_poly n, d;
	char err[TUNE_ERR_MAX];
	tf_rig(&rig, 0, 0, 0, 50, 100);
	assert_int_equal(tune_rig_wob_closed(&rig, &n, &d, err), 0);
	/* k_ax (kp s + ki) / (s^2 + k_ax kp s + k_ax ki) = (20 s + 100)/(s + 10)^2 */
	assert_int_equal(n.deg, 1);
	assert_int_equal(d.deg, 2);
	tf_close(n.c[0], 20, 1e-9, "k_ax kp");
	tf_close(n.c[1], 100, 1e-9, "k_ax ki");
	tf_close(d.c[1], 20, 1e-9, "den s");
	tf_close(d.c[2], 100, 1e-9, "den 1");
	tf_close(cabs(tune_rat_eval(&n, &d, 0)), 1.0, 1e-15, "unit dc gain");
	/* the loop follows the WOB PI gains it is given */
	rig.wob_ki_m_s2_per_n = 0;
	assert_int_equal(tune_rig_wob_closed(&rig, &n, &d, err), 0);
	assert_int_equal(d.deg, 1); /* k_ax kp / (s + k_ax kp) */
	rig.wob_kp_m_s_per_n = 0;
	assert_int_equal(tune_rig_wob_closed(&rig, &n, &d, err), -1);
}

static void test_sign_convention(void **state)
{
	(void)state;
	/* (J2 s^2 + D s + k)(1 + L) must equal
	 * J2 s^2 + D s + k - a1 s K (s + zc) G_s G_a at any s */
	struct tune_rig rig;
	tf_rig(&rig, 0.25, 0.5172, 0.3, 50, 100);
	struct tune_tf g, l;
	char err[TUNE_ERR_MAX];
	assert_int_equal(tune_rig_plant_tf(&rig, &g, err), 0);
	const double K = -1.3, zc = 2.7;
	assert_int_equal(tune_kc_apply(&g, K, zc, &l), 0);
	const struct plant_linear *p = &rig.lin;
	const double complex ss[] = { CMPLX(0.3, 2.0), CMPLX(-1.0, 7.0), CMPLX(0.0, 4.0) };
	for (size_t i = 0; i < 3; i++) {
		const double complex s = ss[i];
		const double complex q = p->j2_kg_m2 * s * s + p->d_nms_rad * s + p->k_nm_rad;
		const double tau_s = rig.t_d_s + rig.t_smp_s;
		const double complex gs = tune_zoh_eval(0.25, s) * cexp(-tau_s * s);
		const double complex ga = (20 * s + 100) / ((s + 10) * (s + 10)) * cexp(-0.3 * s);
		const double complex want = q - p->a1_nm_n * s * K * (s + zc) * gs * ga;
		const double complex got = q * (1 + tune_tf_eval(&l, s));
		tf_close(cabs(got - want), 0, 1e-12 * cabs(want), "characteristic equation");
	}
}

static void test_undelayed_conditions(void **state)
{
	(void)state;
	/* force mode, no delays: stable iff J2 - a1 K > 0 and D - a1 K zc > 0 */
	struct tune_rig rig;
	tf_rig(&rig, 0, 0, 0, 50, 100);
	rig.wob_loop = false;
	rig.t_smp_s = 0;
	struct tune_tf g, l;
	char err[TUNE_ERR_MAX];
	assert_int_equal(tune_rig_plant_tf(&rig, &g, err), 0);
	const double a1 = rig.lin.a1_nm_n, j2 = rig.lin.j2_kg_m2, d = rig.lin.d_nms_rad;
	/* the loop is biproper here (K s (s + zc) over a quadratic): beyond
	 * K = J2/a1 a pole passes through infinity, which the count must see */
	const double ks[] = { -20, -5, 1, 5, 11, 13 }, zcs[] = { -10, -1, 0.5, 3 };
	for (size_t i = 0; i < 6; i++)
		for (size_t j = 0; j < 4; j++) {
			const double K = ks[i], zc = zcs[j];
			const bool want = j2 - a1 * K > 0 && d - a1 * K * zc > 0;
			struct tune_nyquist ny;
			assert_int_equal(tune_kc_apply(&g, K, zc, &l), 0);
			assert_int_equal(tune_nyquist_count(&l, 1.0, &ny, err), 0);
			if (ny.marginal || tune_nyquist_stable(&ny) != want) {
				print_error("K %g zc %g: Nyquist Z %d (marginal %d), want %s\n", K,
					    zc, ny.z_rhp, ny.marginal,
					    want ? "stable" : "unstable");
				fail();
			}
		}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_linearisation),
		cmocka_unit_test(test_wob_loop),
		cmocka_unit_test(test_sign_convention),
		cmocka_unit_test(test_undelayed_conditions),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
