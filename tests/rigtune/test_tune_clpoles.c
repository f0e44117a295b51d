/*
 * test_tune_clpoles.c - closed-loop poles against cases with known
 * answers: a rational loop (quadratic formula), the delayed integrator
 * s + k e^(-tau s) = 0 (roots on the axis at k tau = pi/2, and the real
 * root W0(-k tau)/tau by Lambert's W), the rig loop without delays against
 * PHYSICS.md's undelayed characteristic polynomial, and the sampled-data
 * model against its continuous limit and its open loop.
 */
#include <complex.h>
#include <math.h>

#include <gsl/gsl_sf_lambert.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_clpoles.h"
#include "tools/rigtune/tune_roots.h"
#include "tools/rigtune/tune_sampled.h"

static void poles(const struct tune_tf *tf, double k, struct tune_clpoles *cl)
{
	char err[TUNE_ERR_MAX];
	if (tune_clpoles_compute(tf, k, cl, err) < 0) {
		print_error("clpoles: %s\n", err);
		fail();
	}
}

static void test_rational(void **state)
{
	(void)state;
	/* 1/((s+1)(s+2)) with k = 10: s^2 + 3 s + 12 = 0 */
	struct tune_tf tf;
	struct tune_clpoles cl;
	tf_make(&tf, "1", "1 3 2", 0);
	poles(&tf, 10.0, &cl);
	assert_int_equal(cl.n, 2);
	tf_close(creal(cl.pole[0]), -1.5, 1e-12, "re");
	tf_close(fabs(cimag(cl.pole[0])), sqrt(12 - 2.25), 1e-12, "im");
	tf_close(cl.abscissa_s, -1.5, 1e-12, "abscissa");
	assert_int_equal(cl.n_rhp, 0);
}

static void test_delayed_integrator_axis(void **state)
{
	(void)state;
	/* k e^(-tau s)/s with k tau = pi/2: s = +-j k exactly */
	struct tune_tf tf;
	struct tune_clpoles cl;
	const double tau = 0.5, k = M_PI / 2 / tau;
	tf_make(&tf, "1", "1 0", tau);
	poles(&tf, k, &cl);
	assert_true(cl.exact[0]);
	tf_close(creal(cl.pole[0]), 0.0, 1e-9, "on the axis");
	tf_close(fabs(cimag(cl.pole[0])), k, 1e-9, "at w = k");
	assert_true(cl.ord.delay[0] >= 2);
	/* slightly less gain: into the left half plane; more: out of it */
	poles(&tf, 0.95 * k, &cl);
	assert_true(cl.abscissa_s < 0);
	poles(&tf, 1.05 * k, &cl);
	assert_true(cl.abscissa_s > 0);
	assert_int_equal(cl.n_rhp, 2);
}

static void test_delayed_integrator_lambert(void **state)
{
	(void)state;
	/* k tau < 1/e: a real rightmost root s = W0(-k tau)/tau */
	struct tune_tf tf;
	struct tune_clpoles cl;
	const double tau = 1.0, k = 0.2;
	tf_make(&tf, "1", "1 0", tau);
	poles(&tf, k, &cl);
	const double want = gsl_sf_lambert_W0(-k * tau) / tau;
	tf_close(cl.abscissa_s, want, 1e-10, "W0 root");
	tf_close(cimag(cl.pole[0]), 0.0, 0.0, "real");
	/* the Padé-2 model alone misplaces it (why the poles are polished) */
	tf_close(cl.pade_abscissa_s, want, 1e-2, "Padé root near it");
}

static void test_rig_undelayed(void **state)
{
	(void)state;
	/* No hold, no delays, WOB prescribed (force mode): the characteristic
	 * polynomial is (J2 - a1 K) s^2 + (D - a1 K zc) s + k (PHYSICS.md). */
	struct tune_rig rig;
	tf_rig(&rig, 0, 0, 0, 50, 100);
	rig.wob_loop = false;
	rig.t_smp_s = 0;
	struct tune_tf g, l;
	struct tune_clpoles cl;
	char err[TUNE_ERR_MAX];
	assert_int_equal(tune_rig_plant_tf(&rig, &g, err), 0);
	const double K = 5.0, zc = -2.0;
	assert_int_equal(tune_kc_apply(&g, K, zc, &l), 0);
	poles(&l, 1.0, &cl);
	const double a1 = rig.lin.a1_nm_n, j2 = rig.lin.j2_kg_m2;
	struct tune_poly want;
	const double c[] = { j2 - a1 * K, rig.lin.d_nms_rad - a1 * K * zc, rig.lin.k_nm_rad };
	tune_poly_set(&want, c, 3);
	double complex r[TUNE_POLY_MAXDEG];
	assert_int_equal(tune_poly_roots(&want, r), 2);
	assert_int_equal(cl.n, 2);
	tf_close(creal(cl.pole[0]), creal(r[0]), 1e-9, "re");
	tf_close(fabs(cimag(cl.pole[0])), fabs(cimag(r[0])), 1e-9, "im");
}

static void test_sampled(void **state)
{
	(void)state;
	char err[TUNE_ERR_MAX];
	struct tune_sampled sd;
	struct tune_rig rig;
	/* K = 0: the open loop, z = e^(p T) for the plant's poles */
	tf_rig(&rig, 0.25, 0.5172, 0, 50, 100);
	assert_int_equal(tune_sampled_analyse(&rig, 0.0, 1.0, &sd, err), 0);
	assert_true(sd.applies);
	assert_false(sd.stable);
	tf_close(creal(sd.s_equiv), rig.lin.pole[0].re_s, 1e-9, "open-loop growth");
	tf_close(fabs(cimag(sd.s_equiv)), rig.lin.pole[0].im_rad_s, 1e-9, "open-loop frequency");
	/* a short hold: the sampled loop tends to the continuous one */
	tf_rig(&rig, 0.002, 0.5172, 0, 50, 100);
	struct tune_tf g, l;
	struct tune_clpoles cl;
	assert_int_equal(tune_rig_plant_tf(&rig, &g, err), 0);
	assert_int_equal(tune_kc_apply(&g, -1.5, -6.0, &l), 0);
	poles(&l, 1.0, &cl);
	assert_int_equal(tune_sampled_analyse(&rig, -1.5, -6.0, &sd, err), 0);
	tf_close(sd.decay_per_s, -cl.abscissa_s, 0.01 * fabs(cl.abscissa_s), "T -> 0 limit");
	/* no hold: the sampled model does not apply */
	tf_rig(&rig, 0, 0.5172, 0, 50, 100);
	assert_int_equal(tune_sampled_analyse(&rig, -1.5, -6.0, &sd, err), 0);
	assert_false(sd.applies);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rational),
		cmocka_unit_test(test_delayed_integrator_axis),
		cmocka_unit_test(test_delayed_integrator_lambert),
		cmocka_unit_test(test_rig_undelayed),
		cmocka_unit_test(test_sampled),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
