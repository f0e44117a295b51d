/*
 * test_plant_facts.c - the integrated model against closed-form facts:
 * steady windup tau_b/k_t at a stable point; the growth rate of a small
 * perturbation at the unstable default point (50 N, 100 RPM) and its decay
 * at 300 RPM, both against the linearised poles; rigid coupling; no torque
 * off bottom; the end stop holding the windup at 120°; the top drive's lag
 * and acceleration limit; the lead screw, axial contact and penetration.
 */
#include <math.h>
#include <stdlib.h>

#include "tests/rigsim/plant_fixture.h"
#include "tests/testutil.h"
#include "tools/rigsim/plant_linear.h"

static struct plant pl; /* large: keep it off the stack */

static double law(double f, double rpm)
{
	return pf_law_nm(0.07, 0.6, -0.49, 5, f, rpm);
}

static void assert_close(double got, double want, double tol, const char *what)
{
	if (!(fabs(got - want) <= tol)) {
		print_error("%s: got %.12g, want %.12g (|diff| %.3g > %.3g)\n", what, got, want,
			    fabs(got - want), tol);
		fail();
	}
}

/* Runs n steps at input *in, recording omega2 - omega1 or windup. */
enum rec { REC_DW2, REC_WINDUP };
static double *run_record(const struct plant_input *in, size_t n, enum rec what)
{
	double *x = malloc(n * sizeof *x);
	assert_non_null(x);
	struct plant_output o;
	for (size_t i = 0; i < n; i++) {
		plant_step(&pl, in, &o);
		x[i] = what == REC_DW2 ? o.truth.omega2_rad_s - o.truth.omega1_rad_s
				       : o.truth.windup_rad;
	}
	return x;
}

/* Bit lands on the rock at 300 RPM with the spring relaxed; it settles to
 * windup = tau_b / k_t. Heavily damped (c2 does not enter the steady
 * windup) so the settled value is checked tightly, then at the default c2
 * through the centre of the slowly decaying oscillation. */
static void test_steady_windup(void **state)
{
	(void)state;
	const double rpm = 300, w = rpm * PF_RAD_S_PER_RPM;
	const double want = law(50, rpm) / 0.1772;
	struct plant_params p;
	pf_params(&p);
	p.rig.c2_nms_rad = 0.05;
	pf_init(&pl, &p);
	plant_reset_equilibrium(&pl, w, 0.0, 0); /* spinning, windup 0 */
	const struct plant_input in = { .omega1_cmd_rad_s = w, .wob_cmd_n = 50 };
	struct plant_output o;
	plant_run(&pl, &in, 10000, &o);
	assert_close(o.truth.windup_rad, want, 1e-6 * want, "settled windup (c2 = 0.05)");
	assert_close(o.truth.omega2_rad_s, w, 1e-6 * w, "settled bit speed");
	assert_close(o.truth.tob_nm, 0.1772 * want, 1e-6 * want, "TOB = k_t windup");

	pf_params(&p);
	pf_init(&pl, &p);
	plant_reset_equilibrium(&pl, w, 0.0, 0);
	const size_t n = 120000;
	double *x = run_record(&in, n, REC_WINDUP);
	/* last 10 s: centre between the last maximum and minimum */
	double mx = -INFINITY, mn = INFINITY, first_amp;
	for (size_t i = n - 10000; i < n; i++) {
		mx = fmax(mx, x[i]);
		mn = fmin(mn, x[i]);
	}
	double mx0 = -INFINITY, mn0 = INFINITY;
	for (size_t i = 0; i < 2000; i++) {
		mx0 = fmax(mx0, x[i]);
		mn0 = fmin(mn0, x[i]);
	}
	first_amp = 0.5 * (mx0 - mn0);
	free(x);
	print_message("    300 RPM, 50 N: windup centre %.6f rad, tau_b/k_t %.6f rad "
		      "(amplitude %.4f -> %.4f rad in 120 s)\n",
		      0.5 * (mx + mn), want, first_amp, 0.5 * (mx - mn));
	/* the envelope still decays (sigma = -0.0137/s): the max-min midpoint is
	 * biased by about A sigma T / 4 = 3e-4 rad, hence 0.3% */
	assert_close(0.5 * (mx + mn), want, 0.003 * want, "windup centre (default c2)");
	assert_true(0.5 * (mx - mn) < 0.25 * first_amp); /* stable: it decays */
}

/* Growth (or decay) rate of a small perturbation from the equilibrium:
 * fitted to the peaks of omega2 - omega1 over t_fit seconds. */
static double fitted_rate(double rpm, double t_fit, double dw)
{
	struct plant_params p;
	pf_params(&p);
	pf_init(&pl, &p);
	const double w = rpm * PF_RAD_S_PER_RPM;
	plant_reset_equilibrium(&pl, w, 50, 0);
	double y[PLANT_NY];
	plant_get_state(&pl, y);
	y[PLANT_Y_OMEGA2] += dw;
	plant_set_state(&pl, y);
	const struct plant_input in = { .omega1_cmd_rad_s = w, .wob_cmd_n = 50 };
	const size_t n = (size_t)(t_fit / p.sim.step_s);
	double *x = run_record(&in, n, REC_DW2);
	struct pf_peaks pk;
	pf_find_peaks(x, n, p.sim.step_s, p.sim.step_s, &pk);
	const double sigma = pf_log_slope(&pk);
	assert_true(pk.n >= 10);
	pf_free_peaks(&pk);
	free(x);
	return sigma;
}

static void test_growth_rate_default(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	struct plant_linear L;
	assert_int_equal(plant_linearise(&p.rig, &p.rock, 50, 100, &L), 0);
	/* 1 mm/s... 1e-3 rad/s grows e^(0.118*40) = 110 times: still 1% of omega */
	const double sigma = fitted_rate(100, 40.0, 1e-3);
	print_message("    50 N, 100 RPM: fitted growth rate %.6f 1/s, linearised %.6f 1/s "
		      "(%+.4f%%)\n",
		      sigma, L.pole[0].re_s, 100 * (sigma - L.pole[0].re_s) / L.pole[0].re_s);
	assert_false(L.stable);
	assert_true(sigma > 0);
	assert_close(sigma, L.pole[0].re_s, 0.05 * fabs(L.pole[0].re_s), "growth rate");
	/* and against the closed form, not the library */
	const double d = -0.49 * law(50, 100) / (100 * PF_RAD_S_PER_RPM) + 0.001;
	assert_close(sigma, -d / (2 * 0.011), 0.05 * fabs(d / 0.022), "growth rate, closed form");
}

static void test_stable_at_300(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	struct plant_linear L;
	assert_int_equal(plant_linearise(&p.rig, &p.rock, 50, 300, &L), 0);
	const double sigma = fitted_rate(300, 60.0, 0.05);
	print_message("    50 N, 300 RPM: fitted decay rate %.6f 1/s, linearised %.6f 1/s (%+.4f%%)\n",
		      sigma, L.pole[0].re_s, 100 * (sigma - L.pole[0].re_s) / L.pole[0].re_s);
	assert_true(L.stable);
	assert_true(sigma < 0);
	assert_close(sigma, L.pole[0].re_s, 0.05 * fabs(L.pole[0].re_s), "decay rate");
}

static void test_rigid_coupling(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	p.sim.coupling = PLANT_COUPLING_RIGID;
	p.sensors.omega2_lsb_rad_s = 0.0;
	pf_init(&pl, &p);
	struct plant_input in = { .omega1_cmd_rad_s = 0, .wob_cmd_n = 30 };
	struct plant_output o;
	for (int i = 0; i < 3000; i++) {
		in.omega1_cmd_rad_s = (i < 1500 ? 200 : 80) * PF_RAD_S_PER_RPM;
		plant_step(&pl, &in, &o);
		assert_true(o.truth.omega2_rad_s == o.truth.omega1_rad_s);
		assert_true(o.truth.windup_rad == 0.0);
		assert_true(o.truth.theta2_rad == o.truth.theta1_rad);
		assert_true(o.truth.domega2_rad_s2 == o.truth.domega1_rad_s2);
		assert_close(o.truth.tob_nm, law(30, o.truth.omega1_rad_s / PF_RAD_S_PER_RPM),
			     1e-12, "rigid TOB");
		if (o.gyro_fresh)
			assert_true(o.gyro.omega2_rad_s == o.truth.omega2_rad_s);
	}
	assert_close(o.truth.omega1_rad_s, 80 * PF_RAD_S_PER_RPM, 1e-9, "rigid speed settled");
	assert_false(o.truth.stop_contact);
	assert_int_equal(o.truth.stop_contacts, 0);
}

static void test_off_bottom(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	pf_init(&pl, &p);
	const double wobs[] = { 0.0, -10.0 };
	for (int k = 0; k < 2; k++) {
		plant_reset(&pl);
		const struct plant_input in = { .omega1_cmd_rad_s = 100 * PF_RAD_S_PER_RPM,
						.wob_cmd_n = wobs[k] };
		struct plant_output o;
		for (int i = 0; i < 5000; i++) {
			plant_step(&pl, &in, &o);
			assert_true(o.truth.tob_nm == 0.0);
			assert_true(o.truth.wob_n == 0.0);
			assert_true(o.truth.depth_m == 0.0);
			if (o.loadcell_fresh)
				assert_true(o.loadcell.tob_nm == 0.0 && o.loadcell.wob_n == 0.0);
		}
		/* no bit torque: only c2 damps, the bit oscillates about omega1 */
		assert_true(fabs(o.truth.windup_rad) < 2.7);
	}
	/* steps mode with the carriage short of the rock face */
	p.axial.mode = PLANT_AXIAL_STEPS;
	pf_init(&pl, &p);
	const struct plant_input in = { .omega1_cmd_rad_s = 100 * PF_RAD_S_PER_RPM,
					.carriage_steps = 1599 }; /* face at 1 mm = 1600 steps */
	struct plant_output o;
	for (int i = 0; i < 2000; i++) {
		plant_step(&pl, &in, &o);
		assert_true(o.truth.tob_nm == 0.0 && o.truth.wob_n == 0.0);
	}
	assert_true(o.truth.depth_m == 0.0);
}

/* WOB 500 N with the top drive creeping at 1 RPM: the law's rising branch
 * (below the breakaway speed) would need tau_b/k_t = 3.0 rad of windup, the
 * stop holds it at 120° plus the contact's compliance, with the bit carried
 * along by the stop. */
static void creep_into_stop(double sign)
{
	struct plant_params p;
	pf_params(&p);
	pf_init(&pl, &p);
	const double xs = 2 * M_PI / 3, rpm = 1.0;
	const double tau = law(500, rpm);
	assert_true(tau / 0.1772 > 1.4 * xs);
	const struct plant_input in = { .omega1_cmd_rad_s = sign * rpm * PF_RAD_S_PER_RPM,
					.wob_cmd_n = 500 };
	struct plant_output o;
	double peak = 0;
	for (int i = 0; i < 40000; i++) {
		plant_step(&pl, &in, &o);
		peak = fmax(peak, sign * o.truth.windup_rad);
	}
	const double want = xs + (tau - 0.1772 * xs) / (0.1772 + 1000);
	print_message("    creeping into the stop (%+.0f RPM, 500 N): peak %.5f°, settled %.5f°, "
		      "contacts %llu\n",
		      sign * rpm, peak * 180 / M_PI, sign * o.truth.windup_rad * 180 / M_PI,
		      (unsigned long long)o.truth.stop_contacts);
	assert_true(peak < xs + 0.1 * M_PI / 180);
	assert_close(o.truth.windup_rad, sign * want, 1e-6, "settled on the stop");
	assert_true(o.truth.stop_contact);
	assert_int_equal(o.truth.stop_contacts, 1);
	assert_close(o.truth.omega2_rad_s, in.omega1_cmd_rad_s, 1e-6, "carried by the stop");
	assert_close(o.truth.tau_stop_nm, sign * (tau - 0.1772 * sign * o.truth.windup_rad), 1e-6,
		     "stop torque");
	assert_true(sign * o.truth.tau_stop_nm > 0);
}

/* 500 N at 30 RPM: violent stick-slip that slams the windup into the stop
 * every cycle; the stop still holds it within 1° of 120°. */
static void slam_into_stop(double sign)
{
	struct plant_params p;
	pf_params(&p);
	pf_init(&pl, &p);
	const double xs = 2 * M_PI / 3;
	const struct plant_input in = { .omega1_cmd_rad_s = sign * 30 * PF_RAD_S_PER_RPM,
					.wob_cmd_n = 500 };
	struct plant_output o;
	double peak = 0;
	for (int i = 0; i < 20000; i++) {
		plant_step(&pl, &in, &o);
		peak = fmax(peak, sign * o.truth.windup_rad);
	}
	print_message("    slamming into the stop (%+.0f RPM, 500 N): peak %.4f°, %llu contacts "
		      "in 20 s\n",
		      sign * 30, peak * 180 / M_PI, (unsigned long long)o.truth.stop_contacts);
	assert_true(peak > xs && peak < xs + 1.0 * M_PI / 180);
	assert_true(o.truth.stop_contacts >= 5);
}

static void test_end_stop(void **state)
{
	(void)state;
	creep_into_stop(1.0);
	creep_into_stop(-1.0);
	slam_into_stop(1.0);
	slam_into_stop(-1.0);
}

/* The equilibrium on the stop (plant_reset_equilibrium, plant_linearise)
 * is a fixed point of the integrated model. */
static void test_equilibrium_on_stop(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	pf_init(&pl, &p);
	struct plant_linear L;
	assert_int_equal(plant_linearise(&p.rig, &p.rock, 500, 30, &L), 0);
	assert_true(L.on_stop);
	plant_reset_equilibrium(&pl, L.omega_rad_s, 500, 0);
	const struct plant_input in = { .omega1_cmd_rad_s = L.omega_rad_s, .wob_cmd_n = 500 };
	struct plant_output o;
	plant_run(&pl, &in, 1000, &o);
	assert_close(o.truth.windup_rad, L.windup0_rad, 1e-12, "stays on the stop");
	assert_close(o.truth.omega2_rad_s, L.omega_rad_s, 1e-9, "speed on the stop");
	assert_true(o.truth.stop_contact);
	assert_int_equal(o.truth.stop_contacts, 0); /* started there: no new contact */
}

/* Step command 0 -> 100 RPM: rate-limited at 100 rad/s² until the lag asks
 * for less, then exponential with tau = 20 ms. */
static void test_topdrive(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	p.sim.coupling = PLANT_COUPLING_RIGID;
	pf_init(&pl, &p);
	const double wc = 100 * PF_RAD_S_PER_RPM, a = 100, lag = 0.020;
	const double t1 = (wc - a * lag) / a;
	const struct plant_input in = { .omega1_cmd_rad_s = wc };
	struct plant_output o;
	double worst = 0;
	for (int i = 0; i < 300; i++) {
		plant_step(&pl, &in, &o);
		const double t = o.truth.t_s;
		const double want = t < t1 ? a * t : wc - a * lag * exp(-(t - t1) / lag);
		worst = fmax(worst, fabs(o.truth.omega1_rad_s - want));
	}
	assert_true(worst < 1e-3 * wc);
	assert_close(o.truth.omega1_rad_s, wc - a * lag * exp(-(0.3 - t1) / lag), 1e-6,
		     "speed at 0.3 s");
}

static void test_axial(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	p.axial.mode = PLANT_AXIAL_STEPS;
	p.sim.coupling = PLANT_COUPLING_RIGID;
	pf_init(&pl, &p);
	/* at rest: the carriage 80 steps past the face (1 mm = 1600 steps) is 50 N */
	struct plant_input in = { .carriage_steps = 1680 };
	struct plant_output o;
	plant_step(&pl, &in, &o);
	assert_close(o.truth.carriage_m, 1680 * 0.625e-6, 1e-15, "carriage");
	assert_close(o.truth.wob_n, 50.0, 1e-9, "50 N");
	assert_true(o.truth.depth_m == 0.0); /* not turning: no penetration */
	in.carriage_steps = 3200;            /* one screw turn = 2 mm */
	plant_step(&pl, &in, &o);
	assert_close(o.truth.carriage_m, 0.002, 1e-15, "one turn of the screw");

	/* turning at 100 RPM with the carriage held: WOB decays as
	 * exp(-k_ax k_pen n t), n = 100/60 rev/s; the depth takes up the rest */
	const double w = 100 * PF_RAD_S_PER_RPM, n_rev = 100.0 / 60.0;
	plant_reset_equilibrium(&pl, w, 50, 1680);
	in = (struct plant_input){ .omega1_cmd_rad_s = w, .carriage_steps = 1680 };
	plant_run(&pl, &in, 1000, &o);
	const double f1 = 50 * exp(-1e6 * 1e-6 * n_rev * 1.0);
	assert_close(o.truth.wob_n, f1, 1e-7 * 50, "WOB after 1 s");
	assert_close(o.truth.depth_m, (50 - f1) / 1e6, 1e-12, "depth after 1 s");
	assert_close(o.truth.tob_nm, law(f1, 100), 1e-9, "TOB follows WOB");

	/* feeding at the rate of penetration at 50 N holds 50 N on average */
	const double v = 50 * 1e-6 * n_rev; /* 0.0833 mm/s */
	plant_reset_equilibrium(&pl, w, 50, 1680);
	double x0 = 1680 * 0.625e-6, sum = 0;
	int cnt = 0;
	for (int i = 0; i < 20000; i++) {
		in.carriage_steps = (int64_t)floor((x0 + v * (i + 1) * 1e-3) / 0.625e-6);
		plant_step(&pl, &in, &o);
		if (i >= 10000) {
			sum += o.truth.wob_n;
			cnt++;
		}
	}
	/* mean WOB = mean rate of penetration / (k_pen n) = v / (k_pen n) = 50 N,
	 * to within the carriage's one-step (0.625 um) granularity over 10 s */
	assert_close(sum / cnt, 50.0, 0.05, "WOB at the balancing feed");
	assert_close(o.truth.depth_m, v * 20.0, 2e-6, "depth at the balancing feed");

	/* turning backwards on bottom: torque, but no penetration */
	plant_reset_equilibrium(&pl, -w, 50, 1680);
	in = (struct plant_input){ .omega1_cmd_rad_s = -w, .carriage_steps = 1680 };
	plant_run(&pl, &in, 2000, &o);
	assert_true(o.truth.depth_m == 0.0);
	assert_close(o.truth.wob_n, 50.0, 1e-9, "WOB held while reversing");
	assert_close(o.truth.tob_nm, -law(50, 100), 1e-12, "reverse TOB");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_steady_windup),
		cmocka_unit_test(test_growth_rate_default),
		cmocka_unit_test(test_stable_at_300),
		cmocka_unit_test(test_rigid_coupling),
		cmocka_unit_test(test_off_bottom),
		cmocka_unit_test(test_end_stop),
		cmocka_unit_test(test_equilibrium_on_stop),
		cmocka_unit_test(test_topdrive),
		cmocka_unit_test(test_axial),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
