/*
 * test_mitigation.c - the design loop of issue 4, end to end through the
 * programs: rigtune designs (K, zc) for the paper's field telemetry (hold
 * T = 0.25 s, delay t_d = 0.5172 s, no axial delay) at the default point;
 * the gains are read from its JSON (not a constant); rigsim --offline runs
 * config/scenarios/mitigation.scn (60 s of WOB control into stick-slip,
 * then feedback) with that design and that telemetry. The feedback phase
 * must end with SSS below 0.1; the WOB phase must show developed stick-slip.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigtune/json_min.h"
#include "tests/testutil.h"

#ifndef RIGTUNE_BIN
#error "RIGTUNE_BIN must name rigtune"
#endif
#ifndef RIGSIM_BIN
#error "RIGSIM_BIN must name rigsim"
#endif

#define TELEMETRY "--set telemetry.hold=true --set telemetry.delay=direct"

static void test_rigtune_design_mitigates_stick_slip_offline(void **state)
{
	(void)state;
	int st;
	char *tune = tu_run(RIGTUNE_BIN " -c config/sim.ini " TELEMETRY " --json", &st);
	assert_int_equal(st, 0);
	assert_true(json_valid(tune));
	bool exists = false;
	double k, zc;
	assert_true(json_bool(tune, "recommended.exists", &exists));
	assert_true(exists);
	assert_true(json_number(tune, "recommended.k_n_s2_per_rad", &k));
	assert_true(json_number(tune, "recommended.zc_per_s", &zc));
	free(tune);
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

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rigtune_design_mitigates_stick_slip_offline),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
