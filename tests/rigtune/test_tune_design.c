/*
 * test_tune_design.c - the recommended design and the D-decomposition at
 * the design case (T = 0.25 s, t_d = 0.5172 s, no axial delay,
 * 50 N, 100 RPM, as-built J2): a design exists, meets the gain margin both
 * ways, is stable by every model and decays; the D-decomposition's
 * Nyquist verdicts agree with the closed-loop poles at its test points and
 * put the design in a stable region; with a delay far beyond the bit
 * mode's period no stabilising design exists, and both methods say so.
 */
#include <math.h>
#include <stdlib.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_clpoles.h"
#include "tools/rigtune/tune_dd.h"
#include "tools/rigtune/tune_design.h"
#include "tools/rigtune/tune_sampled.h"

static struct tune_rig rig;
static struct tune_tf g;

static void setup_case(double t_d)
{
	char err[TUNE_ERR_MAX];
	tf_rig(&rig, 0.25, t_d, 0, 50, 100);
	assert_int_equal(tune_rig_plant_tf(&rig, &g, err), 0);
}

static struct tune_design_opts opts(void);

/* The design case's recommendation, computed once for the tests that use it. */
static const struct tune_design *design_case(void)
{
	static struct tune_design d;
	static bool done;
	char err[TUNE_ERR_MAX];
	setup_case(0.5172);
	if (!done) {
		const struct tune_design_opts o = opts();
		assert_int_equal(tune_design_run(&g, &o, &d, err), 0);
		done = true;
	}
	return &d;
}

static struct tune_design_opts opts(void)
{
	struct tune_design_opts o = {
		.grid_k = 41, .grid_zc = 41, .gm_min = 2.0, .seeds = 3, .sampled = &rig
	};
	tune_rig_window(&rig, &o.k_min, &o.k_max, &o.zc_min, &o.zc_max);
	return o;
}

static void test_design_case(void **state)
{
	(void)state;
	const struct tune_design d = *design_case();
	const struct tune_design_opts o = opts();
	char err[TUNE_ERR_MAX];
	assert_true(d.found);
	assert_true(d.any_stable);
	print_message("design case: K = %.6g N s^2/rad, zc = %.6g 1/s, decay %.4g 1/s, GM %.4g "
		      "(up %.4g, down %.4g), PM %.4g deg, DM %.4g s\n",
		      d.k_n_s2_per_rad, d.zc_per_s, d.decay_per_s, d.m.gm, d.m.gm_up, d.m.gm_down,
		      d.m.pm_deg, d.m.dm_s);
	/* the requirement, re-checked from scratch */
	struct tune_tf l;
	struct tune_margins m;
	struct tune_clpoles cl;
	struct tune_sampled sd;
	assert_int_equal(tune_kc_apply(&g, d.k_n_s2_per_rad, d.zc_per_s, &l), 0);
	assert_int_equal(tune_margins_compute(&l, &m, err), 0);
	assert_true(m.stable);
	assert_true(m.gm_up >= 2.0 && m.gm_down >= 2.0);
	assert_int_equal(m.ny.p_rhp, 2); /* the open loop is the unstable bit mode */
	assert_int_equal(tune_clpoles_compute(&l, 1.0, &cl, err), 0);
	assert_false(cl.uncertain);
	assert_int_equal(cl.n_rhp, 0);
	assert_int_equal(tune_sampled_analyse(&rig, d.k_n_s2_per_rad, d.zc_per_s, &sd, err), 0);
	assert_true(sd.stable);
	tf_close(d.decay_per_s, fmin(-cl.abscissa_s, sd.decay_per_s), 1e-9, "decay reported");
	/* decays several times faster than the open loop grows */
	assert_true(d.decay_per_s > 4 * rig.lin.sigma_s);
	/* a local optimum: small moves do not decay faster while feasible */
	for (int i = 0; i < 4; i++) {
		const double dk = (i == 0 ? 1 : i == 1 ? -1 : 0) * 0.02;
		const double dz = (i == 2 ? 1 : i == 3 ? -1 : 0) * 0.1;
		double decay;
		struct tune_margins mm;
		const int f = tune_design_eval(&g, &o, d.k_n_s2_per_rad + dk, d.zc_per_s + dz,
					       &decay, &mm, err);
		assert_true(f >= 0);
		if (f)
			assert_true(decay <= d.decay_per_s + 1e-3);
	}
}

static void test_region_agrees(void **state)
{
	(void)state;
	const struct tune_design d = *design_case();
	const struct tune_design_opts o = opts();
	const struct tune_dd_opts w = { o.k_min, o.k_max, o.zc_min, o.zc_max, 21 };
	struct tune_dd dd;
	char err[TUNE_ERR_MAX];
	assert_int_equal(tune_dd_compute(&g, &w, &dd, err), 0);
	assert_false(dd.real_root_boundary); /* G(0) = 0 */
	assert_true(dd.nstable > 0);
	assert_true(dd.nlocus > 10);
	/* every tested interval: the Nyquist verdict matches the exact poles */
	int checked = 0;
	for (size_t i = 0; i < dd.niv; i += 3) {
		const struct tune_dd_interval *v = &dd.iv[i];
		if (v->marginal || v->k_test == 0.0)
			continue;
		struct tune_tf l;
		struct tune_clpoles cl;
		assert_int_equal(tune_kc_apply(&g, v->k_test, v->zc, &l), 0);
		assert_int_equal(tune_clpoles_compute(&l, 1.0, &cl, err), 0);
		if (cl.n_rhp != v->z_rhp) {
			print_error("K %g zc %g: Nyquist %d, poles %d\n", v->k_test, v->zc,
				    v->z_rhp, cl.n_rhp);
			fail();
		}
		checked++;
	}
	assert_true(checked > 20);
	const int r = tune_dd_region_at(&dd, d.k_n_s2_per_rad, d.zc_per_s);
	assert_true(r >= 0);
	assert_int_equal(dd.rg[r].z_rhp, 0);
	tune_dd_free(&dd);
}

static void test_no_design(void **state)
{
	(void)state;
	/* t_d = 10 s, over six periods of the unstable bit mode (at 6 s a few
	 * designs still stabilise, with a gain margin near 1.2) */
	setup_case(10.0);
	struct tune_design_opts o = opts();
	o.grid_k = o.grid_zc = 21;
	struct tune_design d;
	char err[TUNE_ERR_MAX];
	assert_int_equal(tune_design_run(&g, &o, &d, err), 0);
	assert_false(d.found);
	assert_false(d.any_stable);
	assert_int_equal(d.n_stable, 0);
	const struct tune_dd_opts w = { o.k_min, o.k_max, o.zc_min, o.zc_max, 11 };
	struct tune_dd dd;
	assert_int_equal(tune_dd_compute(&g, &w, &dd, err), 0);
	assert_int_equal(dd.nstable, 0);
	tune_dd_free(&dd);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_design_case),
		cmocka_unit_test(test_region_agrees),
		cmocka_unit_test(test_no_design),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
