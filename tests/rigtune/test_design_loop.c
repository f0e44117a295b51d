/*
 * test_design_loop.c - issue 4's design loop, end to end through the
 * programs, with the paper's field telemetry (hold T = 0.25 s, delay
 * t_d = 0.5172 s, no axial delay) at the default point:
 *  - mitigation: rigtune's recommended (K, zc), read from its JSON (not a
 *    constant), run offline on config/scenarios/mitigation.scn (60 s of WOB
 *    control into stick-slip, then feedback): the feedback phase must end
 *    with SSS below 0.1, the WOB phase must show developed stick-slip;
 *  - verdicts: for designs inside and outside the region rigtune reports
 *    (its recommendation, no feedback, the recommendation with K's sign
 *    flipped, another design it calls stable), `rigtune check K ZC --json`
 *    says stable or not, and config/scenarios/perturb.scn, started at the
 *    drilling equilibrium with a kick, must decay (the bit-speed swing at
 *    20-25 s below that of the first second) or grow (to more than twice it)
 *    accordingly;
 *  - where the models part: a design the paper's Padé-2 calls stable and
 *    the exact delays and the exact sampled-data loop call unstable grows
 *    into stick-slip in 200 s of simulation.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/rigtune/json_min.h"
#include "tests/testutil.h"

#ifndef RIGTUNE_BIN
#error "RIGTUNE_BIN must name rigtune"
#endif
#ifndef RIGSIM_BIN
#error "RIGSIM_BIN must name rigsim"
#endif

#define TELEMETRY "--set telemetry.hold=true --set telemetry.delay=direct"

/* rigtune's recommended design for the field telemetry, from its JSON. */
static void recommended(double *k, double *zc)
{
	int st;
	char *tune = tu_run(RIGTUNE_BIN " -c config/sim.ini " TELEMETRY " --json", &st);
	assert_int_equal(st, 0);
	assert_true(json_valid(tune));
	bool exists = false;
	assert_true(json_bool(tune, "recommended.exists", &exists));
	assert_true(exists);
	assert_true(json_number(tune, "recommended.k_n_s2_per_rad", k));
	assert_true(json_number(tune, "recommended.zc_per_s", zc));
	free(tune);
}

static void test_rigtune_design_mitigates_stick_slip_offline(void **state)
{
	(void)state;
	int st;
	double k, zc;
	recommended(&k, &zc);
	printf("rigtune's design: K = %.6g N*s^2/rad, zc = %.6g 1/s\n", k, zc);

	char cmd[512];
	snprintf(cmd, sizeof cmd,
		 RIGSIM_BIN " --offline -c config/sim.ini --scenario config/scenarios/mitigation.scn "
			    TELEMETRY " --set control.feedback_k_n_s2_per_rad=%.17g"
				      " --set control.feedback_zc_per_s=%.17g --json",
		 k, zc);
	char *sim = tu_run(cmd, &st);
	assert_int_equal(st, 0);
	assert_true(json_valid(sim));
	char name[32];
	double wob_sss, wob_sss_max, wob_stuck, fb_sss_end, fb_sss, fb_stuck, refused, trips;
	assert_true(json_string(sim, "phases.0.name", name, sizeof name));
	assert_string_equal(name, "wob");
	assert_true(json_number(sim, "phases.0.sss", &wob_sss));
	assert_true(json_number(sim, "phases.0.sss_max", &wob_sss_max));
	assert_true(json_number(sim, "phases.0.stuck_s", &wob_stuck));
	assert_true(json_string(sim, "phases.1.name", name, sizeof name));
	assert_string_equal(name, "feedback");
	assert_true(json_number(sim, "phases.1.sss_end", &fb_sss_end));
	assert_true(json_number(sim, "phases.1.sss", &fb_sss));
	assert_true(json_number(sim, "phases.1.stuck_s", &fb_stuck));
	assert_true(json_number(sim, "refused", &refused));
	assert_true(json_number(sim, "trips", &trips));
	free(sim);
	printf("WOB phase: SSS %.3f (max %.3f), stuck %.2f s; feedback phase: SSS at its end "
	       "%.4f (mean %.3f), stuck %.2f s\n",
	       wob_sss, wob_sss_max, wob_stuck, fb_sss_end, fb_sss, fb_stuck);
	assert_true(refused == 0 && trips == 0);
	/* developed stick-slip before: the bit sticks, the severity peaks above 1 */
	assert_true(wob_stuck > 3.0);
	assert_true(wob_sss_max > 1.0);
	/* mitigated after: the criterion */
	assert_true(fb_sss_end < 0.1);
}

static bool rigtune_stable(double k, double zc)
{
	char cmd[512];
	snprintf(cmd, sizeof cmd, RIGTUNE_BIN " check %.17g %.17g -c config/sim.ini " TELEMETRY " --json",
		 k, zc);
	int st;
	char *out = tu_run(cmd, &st);
	assert_true(st == 0 || st == 1); /* 1: an unstable verdict */
	bool stable;
	assert_true(json_bool(out, "design.stable", &stable));
	free(out);
	assert_int_equal(st, stable ? 0 : 1);
	return stable;
}

/* Peak-to-peak bit speed (RPM) in the first second (the kick and its first
 * swings) and in the scenario's late phase (perturb.scn: 20 to 25 s). */
static void simulate_scn(const char *scn, double k, double zc, double *early, double *late)
{
	char cmd[768];
	snprintf(cmd, sizeof cmd,
		 RIGSIM_BIN " --offline -c config/sim.ini --scenario %s "
			    TELEMETRY " --set plant.start=equilibrium --set plant.start_kick_rad_s=0.3"
				      " --set control.omega_ramp_rad_s2=10000"
				      " --set control.feedback_k_n_s2_per_rad=%.17g"
				      " --set control.feedback_zc_per_s=%.17g --json",
		 scn, k, zc);
	int st;
	char *out = tu_run(cmd, &st);
	assert_int_equal(st, 0);
	double mn, mx, refused;
	char name[16];
	assert_true(json_number(out, "refused", &refused));
	assert_true(refused == 0);
	assert_true(json_string(out, "phases.0.name", name, sizeof name));
	assert_string_equal(name, "start");
	assert_true(json_number(out, "phases.0.omega2_min_rpm", &mn));
	assert_true(json_number(out, "phases.0.omega2_max_rpm", &mx));
	*early = mx - mn;
	assert_true(json_string(out, "phases.3.name", name, sizeof name));
	assert_string_equal(name, "late");
	assert_true(json_number(out, "phases.3.omega2_min_rpm", &mn));
	assert_true(json_number(out, "phases.3.omega2_max_rpm", &mx));
	*late = mx - mn;
	free(out);
}

static void simulate(double k, double zc, double *early, double *late)
{
	simulate_scn("config/scenarios/perturb.scn", k, zc, early, late);
}

/* rigtune check's verdicts of the three models on one design. */
static void verdicts(double k, double zc, bool *exact, bool *pade2, bool *sampled, double *gm_exact,
		     double *gm_pade2)
{
	char cmd[512];
	snprintf(cmd, sizeof cmd, RIGTUNE_BIN " check %.17g %.17g -c config/sim.ini " TELEMETRY " --json",
		 k, zc);
	int st;
	char *out = tu_run(cmd, &st);
	assert_true(json_bool(out, "design.exact.stable", exact));
	assert_true(json_bool(out, "design.pade2.stable", pade2));
	assert_true(json_bool(out, "design.sampled.stable", sampled));
	assert_true(json_number(out, "design.exact.gain_margin_up", gm_exact));
	assert_true(json_number(out, "design.pade2.gain_margin_up", gm_pade2));
	free(out);
}

/* The case rigtune exists for: along the recommended design's K, between
 * the gain the exact delays allow and the larger one the paper's Padé-2
 * allows, Padé-2 calls the loop stable, the exact delays and the exact
 * sampled-data loop call it unstable, and 200 s of simulation from a kick
 * at the drilling equilibrium grow into stick-slip; a design inside all
 * three (0.9 of the exact limit) stays at the noise floor. */
static void test_pade_misjudges_what_the_simulation_rejects(void **state)
{
	(void)state;
	double k, zc;
	recommended(&k, &zc);
	bool ex, pa, sa;
	double gm_ex, gm_pa;
	verdicts(k, zc, &ex, &pa, &sa, &gm_ex, &gm_pa);
	assert_true(ex && pa && sa);
	assert_true(gm_pa > 1.05 * gm_ex); /* the two models part here */
	char scn[96];
	snprintf(scn, sizeof scn, "/tmp/rtrig-tune-long.%d.scn", (int)getpid());
	FILE *f = fopen(scn, "w");
	assert_non_null(f);
	fputs("0 mode wob\n0.001 mode feedback\n1 phase early\n20 phase mid\n180 phase late\n"
	      "200 end\n",
	      f);
	assert_int_equal(fclose(f), 0);
	const double between = k * (gm_ex + 0.75 * (gm_pa - gm_ex)), inside = k * 0.9 * gm_ex;
	double early, late;
	verdicts(between, zc, &ex, &pa, &sa, &gm_ex, &gm_pa);
	simulate_scn(scn, between, zc, &early, &late);
	printf("K = %.4f: exact %s, Padé-2 %s, sampled-data %s; simulation: swing %.2f RPM in the "
	       "first second, %.2f RPM at 180-200 s\n",
	       between, ex ? "stable" : "unstable", pa ? "stable" : "unstable",
	       sa ? "stable" : "unstable", early, late);
	assert_true(pa);
	assert_false(ex);
	assert_false(sa);
	assert_true(late > 5 * early); /* stick-slip */
	verdicts(inside, zc, &ex, &pa, &sa, &gm_ex, &gm_pa);
	simulate_scn(scn, inside, zc, &early, &late);
	printf("K = %.4f: exact %s, Padé-2 %s, sampled-data %s; simulation: %.2f RPM, then %.2f RPM\n",
	       inside, ex ? "stable" : "unstable", pa ? "stable" : "unstable",
	       sa ? "stable" : "unstable", early, late);
	assert_true(ex && pa && sa);
	assert_true(late < early);
	unlink(scn);
}

static void test_verdicts_agree_with_simulation(void **state)
{
	(void)state;
	double k, zc;
	recommended(&k, &zc);
	const double designs[][2] = { { k, zc }, { 0, 1 }, { -k, zc }, { -3, -2 } };
	int stable_seen = 0, unstable_seen = 0;
	for (size_t i = 0; i < sizeof designs / sizeof designs[0]; i++) {
		bool stable = rigtune_stable(designs[i][0], designs[i][1]);
		double early, late;
		simulate(designs[i][0], designs[i][1], &early, &late);
		printf("K = %8.4f, zc = %8.4f: rigtune %-8s  simulation: swing %6.2f RPM in the "
		       "first second, %6.2f RPM at 20-25 s\n",
		       designs[i][0], designs[i][1], stable ? "stable" : "unstable", early, late);
		if (stable) {
			stable_seen++;
			assert_true(late < early); /* decays */
		} else {
			unstable_seen++;
			assert_true(late > 2.0 * early); /* grows well beyond the kick */
		}
	}
	assert_true(stable_seen >= 2 && unstable_seen >= 2);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rigtune_design_mitigates_stick_slip_offline),
		cmocka_unit_test(test_verdicts_agree_with_simulation),
		cmocka_unit_test(test_pade_misjudges_what_the_simulation_rejects),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
