/*
 * test_ctl_sweep.c - the identification sweep: staircase levels and order,
 * the plateau table on a test rig with a known down-hole signal (means,
 * standard deviations and sample counts to hand-computed values), the
 * return to idle, an aborted sweep, a feed-rate staircase, Welford's
 * statistics.
 */
#include <math.h>
#include <string.h>

#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"
#include "rtloop/ctl_sweep.h"

static void test_levels_and_welford(void **state)
{
	(void)state;
	assert_double_equal(ctl_sweep_level(5, 62.83, 1, 0), 5, 0);
	assert_double_equal(ctl_sweep_level(5.236, 62.83, 12, 0), 5.236, 0);
	assert_double_equal(ctl_sweep_level(5.236, 62.83, 12, 11), 62.83, 1e-12);
	assert_double_equal(ctl_sweep_level(20, 100, 5, 2), 60, 1e-12);
	struct ctl_welford w;
	ctl_welford_reset(&w);
	static const double x[] = { 2, 4, 4, 4, 5, 5, 7, 9 }; /* mean 5, sum sq dev 32 */
	for (int i = 0; i < 8; i++)
		ctl_welford_add(&w, 1e9 + x[i]); /* large offset: no cancellation */
	assert_double_equal(w.mean, 1e9 + 5, 1e-6);
	assert_double_equal(ctl_welford_std(&w), sqrt(32.0 / 7), 1e-6);
	ctl_welford_reset(&w);
	ctl_welford_add(&w, 3);
	assert_double_equal(ctl_welford_std(&w), 0, 0);
}

/* omega2 = omega1 + 0.3 sin(2 pi 5 t), sampled at 100 Hz: over any 1 s (5
 * whole periods, 100 evenly spaced samples) the mean is omega1 exactly and
 * the sum of squared deviations is 100 * 0.09 / 2 = 4.5. */
static void osc5(struct ct_rig *r, double t, double *w2, double *dw2)
{
	*w2 = r->omega1_rad_s + 0.3 * sin(2 * M_PI * 5 * t);
	*dw2 = 0.3 * 2 * M_PI * 5 * cos(2 * M_PI * 5 * t);
}

static void small_sweep(struct ctl_params *p)
{
	ct_params_default(p);
	p->control.sweep_omega_first_rad_s = 5;
	p->control.sweep_omega_last_rad_s = 10;
	p->control.sweep_omega_steps = 2;
	p->control.sweep_wob_first_n = 20;
	p->control.sweep_wob_last_n = 40;
	p->control.sweep_wob_steps = 2;
	p->control.sweep_settle_s = 0.5;
	p->control.sweep_record_s = 1.0;
	p->control.omega_ramp_rad_s2 = 100;
	p->control.wob_ramp_n_s = 100;
	assert_null(ctl_params_check(p));
}

static void test_table_on_known_signal(void **state)
{
	(void)state;
	struct ctl_params p;
	small_sweep(&p);
	struct ct_rig r;
	ct_rig_init(&r, &p, 1e-4);
	r.downhole = osc5;
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_SWEEP), CTL_OK);
	assert_int_equal(r.out.sweep_plateaus, 4);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_SWEEP), CTL_REFUSED_SWEEP);
	for (int i = 0; i < 20000 && r.out.mode == CTL_MODE_SWEEP; i++) {
		ct_rig_step(&r);
		if (r.out.sweep_phase == CTL_SWEEP_RECORD)
			assert_int_equal(r.out.safety, CTL_SAFETY_OK);
	}
	assert_int_equal(r.out.mode, CTL_MODE_IDLE);
	assert_int_equal(r.out.sweep_phase, CTL_SWEEP_DONE);
	size_t n;
	const struct ctl_plateau *t = ctl_controller_sweep_table(r.c, &n);
	assert_int_equal(n, 4);
	static const double want_w[] = { 5, 10, 5, 10 }, want_f[] = { 20, 20, 40, 40 };
	const double sd = sqrt(4.5 / 99);
	for (size_t i = 0; i < n; i++) {
		assert_true(t[i].complete);
		assert_int_equal(t[i].index, i);
		assert_int_equal(t[i].axial, CTL_SWEEP_AXIAL_WOB);
		assert_double_equal(t[i].omega_sp_rad_s, want_w[i], 1e-12);
		assert_double_equal(t[i].wob_sp_n, want_f[i], 1e-12);
		assert_int_equal(t[i].t_end_ns - t[i].t_begin_ns, 1000000000);
		assert_int_equal(t[i].n_omega2, 100);
		assert_int_equal(t[i].n_omega1, 1000);
		assert_int_equal(t[i].n_load, 1000);
		assert_double_equal(t[i].omega1_mean_rad_s, want_w[i], 1e-12);
		assert_double_equal(t[i].omega1_std_rad_s, 0, 1e-12);
		assert_double_equal(t[i].omega2_mean_rad_s, want_w[i], 1e-9);
		assert_double_equal(t[i].omega2_std_rad_s, sd, 1e-9);
		assert_double_equal(t[i].wob_mean_n, want_f[i], 0.2);
		assert_true(t[i].wob_std_n < 0.2);
		assert_double_equal(t[i].tob_mean_nm, r.tob_per_n * t[i].wob_mean_n, 1e-9);
	}
	/* after the sweep the rig ramps down */
	ct_rig_run(&r, 2);
	assert_double_equal(r.out.omega_cmd_rad_s, 0, 0);
	ct_rig_free(&r);
}

/* Off bottom at the start (a 3 mm gap: 1.5 s at the feed limit) the first
 * WOB plateau waits for the measured WOB to reach its set point before it
 * settles and records: no plateau is averaged with the bit in the air. */
static void test_wob_plateau_waits_for_the_rock(void **state)
{
	(void)state;
	struct ctl_params p;
	small_sweep(&p);
	p.control.sweep_settle_s = 0.1;
	struct ct_rig r;
	ct_rig_init(&r, &p, 3e-3);
	r.downhole = osc5;
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_SWEEP), CTL_OK);
	double t_contact = -1, t_record = -1;
	for (int i = 0; i < 30000 && r.out.mode == CTL_MODE_SWEEP && r.out.sweep_plateau == 0; i++) {
		ct_rig_step(&r);
		double t = (double)i * 1e-3;
		if (t_contact < 0 && r.in.wob_n > 1)
			t_contact = t;
		if (t_record < 0 && r.out.sweep_phase == CTL_SWEEP_RECORD) {
			t_record = t;
			assert_true(fabs(r.in.wob_n - 20) <= p.control.sweep_wob_tol_n + 0.5);
		}
	}
	print_message("bit on the rock at %.3f s, first plateau recording from %.3f s\n",
		      t_contact, t_record);
	assert_true(t_contact > 1.0);
	assert_true(t_record > t_contact);
	size_t n;
	const struct ctl_plateau *t = ctl_controller_sweep_table(r.c, &n);
	assert_true(t[0].complete);
	assert_double_equal(t[0].wob_mean_n, 20, 1.0);
	ct_rig_free(&r);
}

/* Leaving sweep mode mid-way keeps the finished rows and marks the rest. */
static void test_abort_keeps_finished_rows(void **state)
{
	(void)state;
	struct ctl_params p;
	small_sweep(&p);
	struct ct_rig r;
	ct_rig_init(&r, &p, 1e-4);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_SWEEP), CTL_OK);
	while (r.out.sweep_plateau < 1)
		ct_rig_step(&r);
	ct_rig_run(&r, 0.3);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_WOB), CTL_OK);
	assert_int_equal(r.out.sweep_phase, CTL_SWEEP_ABORTED);
	size_t n;
	const struct ctl_plateau *t = ctl_controller_sweep_table(r.c, &n);
	assert_true(t[0].complete);
	for (size_t i = 1; i < n; i++)
		assert_false(t[i].complete);
	ct_rig_free(&r);
}

/* A trip aborts the sweep too. */
static void test_trip_aborts(void **state)
{
	(void)state;
	struct ctl_params p;
	small_sweep(&p);
	struct ct_rig r;
	ct_rig_init(&r, &p, 1e-4);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_SWEEP), CTL_OK);
	ct_rig_run(&r, 1);
	assert_int_equal(ct_rig_request(&r, (struct ctl_request){ .kind = CTL_REQ_ESTOP }), CTL_OK);
	assert_int_equal(r.out.sweep_phase, CTL_SWEEP_ABORTED);
	assert_int_equal(r.out.mode, CTL_MODE_IDLE);
	ct_rig_free(&r);
}

/* Open-loop feed staircase: during recording the feed command is the
 * plateau's rate exactly; WOB settles where the penetration matches it. */
static void test_feed_staircase(void **state)
{
	(void)state;
	struct ctl_params p;
	small_sweep(&p);
	p.control.sweep_axial = CTL_SWEEP_AXIAL_FEED;
	p.control.sweep_feed_first_m_s = 2e-5;
	p.control.sweep_feed_last_m_s = 4e-5;
	p.control.sweep_feed_steps = 2;
	p.control.sweep_omega_steps = 1;
	p.control.sweep_settle_s = 8; /* the axial time constant is 2 pi / (k_ax d omega) = 1.3 s */
	assert_null(ctl_params_check(&p));
	struct ct_rig r;
	ct_rig_init(&r, &p, 2e-5);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_SWEEP), CTL_OK);
	assert_int_equal(r.out.sweep_plateaus, 2);
	for (int i = 0; i < 30000 && r.out.mode == CTL_MODE_SWEEP; i++) {
		ct_rig_step(&r);
		if (r.out.sweep_phase == CTL_SWEEP_RECORD)
			assert_double_equal(r.out.feed_m_s, r.out.sweep_plateau ? 4e-5 : 2e-5, 0);
	}
	assert_int_equal(r.out.sweep_phase, CTL_SWEEP_DONE);
	size_t n;
	const struct ctl_plateau *t = ctl_controller_sweep_table(r.c, &n);
	assert_int_equal(n, 2);
	for (size_t i = 0; i < n; i++) {
		assert_int_equal(t[i].axial, CTL_SWEEP_AXIAL_FEED);
		assert_double_equal(t[i].feed_sp_m_s, i ? 4e-5 : 2e-5, 1e-18);
		/* steady state: feed = d * WOB * omega / 2 pi */
		double wob = t[i].feed_sp_m_s * 2 * M_PI / (r.depth_per_rev_per_n * 5);
		assert_double_equal(t[i].wob_mean_n, wob, 0.05 * wob);
	}
	ct_rig_free(&r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_levels_and_welford),
		cmocka_unit_test(test_table_on_known_signal),
		cmocka_unit_test(test_wob_plateau_waits_for_the_rock),
		cmocka_unit_test(test_abort_keeps_finished_rows),
		cmocka_unit_test(test_trip_aborts),
		cmocka_unit_test(test_feed_staircase),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
