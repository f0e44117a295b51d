/*
 * test_fit_ident.c - the identification loops of issue 4, end to end
 * through the programs:
 *  - rigsim --offline runs config/scenarios/sweep.scn with the rigid
 *    coupling and the configuration's sensor noise (on in config/sim.ini);
 *    rigfit on its plateau table recovers mu, a, b within 5% of the values
 *    rigsim used (read here from the same configuration) and the 95%
 *    intervals contain them, every plateau judged steady and the table's
 *    header recording the rigid coupling; rigfit --recording on the raw
 *    run finds the sweep's 60 plateaus and agrees;
 *  - the same sweep through the spring coupling: rigfit refuses the table
 *    (every plateau stick-slips), naming the coupling from its header;
 *  - config/scenarios/decay.scn and rigfit decay recover c2 within 10% of
 *    rig.c2_nm_s_per_rad, from the measured bit speed and from the windup,
 *    and the natural frequency sqrt(k_t/J2).
 * The law's smoothing (1 - exp(-RPM/RPM0)) is part of the fitted model with
 * RPM0 from the configuration; from 50 RPM it changes the torque by less
 * than 5e-5, which this test also checks is what rigfit reports.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigfit/rf_testlib.h"
#include "tests/testutil.h"
#include "tools/rigsim/offline.h"

#ifndef RIGSIM_BIN
#error "RIGSIM_BIN must name the rigsim program"
#endif
#ifndef RIGFIT_BIN
#error "RIGFIT_BIN must name the rigfit program"
#endif

#define CONFIG "config/sim.ini"

static struct offline_config cfg;

static int setup(void **state)
{
	(void)state;
	char err[CFG_ERR_MAX];
	if (offline_config_load(&cfg, CONFIG, NULL, 0, err) < 0) {
		print_error("%s\n", err);
		return -1;
	}
	return 0;
}

static void run_ok(const char *cmd, char **out)
{
	char *err;
	int st = rf_run(cmd, out, &err);
	if (st != 0)
		fail_msg("%s: exit status %d: %s", cmd, st, err);
	free(err);
}

/* Checks one parameter of rigfit's JSON against the truth. */
static void check_param(const char *json, const char *name, double truth, bool interval)
{
	char key[32];
	snprintf(key, sizeof key, "\"%s\": {", name);
	double v = rf_json_num(json, key, "value"), se = rf_json_num(json, key, "se");
	const char *ci = strstr(strstr(json, key), "\"ci95\": [");
	assert_non_null(ci);
	double lo, hi;
	assert_int_equal(sscanf(ci, "\"ci95\": [%lf, %lf]", &lo, &hi), 2);
	print_message("  %-4s %.6g ± %.2g  95%% [%.6g, %.6g]  rigsim used %g (%+.3f%%)\n", name, v,
		      se, lo, hi, truth, 100 * (v / truth - 1));
	assert_true(fabs(v / truth - 1) < 0.05);
	if (interval)
		assert_true(lo <= truth && truth <= hi);
}

static void test_sweep_identification(void **state)
{
	(void)state;
	assert_true(cfg.plant.sensors.noise); /* the identification runs with sensor noise */
	const char *plat = rf_tmp("plateaus.csv"), *rec = rf_tmp("sweep.csv");
	const char *png = rf_tmp("residuals.png");
	char cmd[2048], *out;
	snprintf(cmd, sizeof cmd,
		 "%s --offline -c " CONFIG " --scenario config/scenarios/sweep.scn "
		 "--set plant.coupling=rigid --plateaus %s --out %s --decimate 10",
		 RIGSIM_BIN, plat, rec);
	run_ok(cmd, &out);
	free(out);
	snprintf(cmd, sizeof cmd, "%s %s -c " CONFIG " --json --png %s", RIGFIT_BIN, plat, png);
	char *err;
	int st = rf_run(cmd, &out, &err);
	bool plotted = st == 0;
	if (st == 1 && strstr(err, "not found (install gnuplot-nox)")) {
		print_message("  gnuplot is not installed: the residual plot is not checked\n");
	} else if (st != 0) {
		fail_msg("%s: exit status %d: %s", cmd, st, err);
	}
	free(err);
	print_message("  plateau table:\n");
	check_param(out, "mu", cfg.plant.rock.mu, true);
	check_param(out, "a", cfg.plant.rock.a, true);
	check_param(out, "b", cfg.plant.rock.b, true);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_kept"), 60); /* 5 WOB x 12 speeds */
	double smin = rf_json_num(out, NULL, "smooth_min");
	assert_true(smin > 1 - 5e-5 && smin < 1);
	assert_true(rf_json_num(out, NULL, "r2") > 0.9999);
	assert_non_null(strstr(out, "\"weighted\": true"));
	/* every plateau of the rigid sweep steady, the coupling read from the header */
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unsteady"), 0);
	assert_non_null(strstr(out, "\"coupling\": \"rigid\""));
	free(out);
	if (plotted) {
		FILE *f = fopen(png, "rb");
		assert_non_null(f);
		unsigned char sig[8];
		assert_int_equal(fread(sig, 1, 8, f), 8);
		assert_int_equal(fclose(f), 0);
		assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
	}
	/* the raw recording: the plateaus are found first */
	snprintf(cmd, sizeof cmd, "%s --recording %s -c " CONFIG " --json", RIGFIT_BIN, rec);
	run_ok(cmd, &out);
	print_message("  raw recording (%d plateaus found):\n",
		      (int)rf_json_num(out, NULL, "plateaus_kept"));
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_kept"), 60);
	check_param(out, "mu", cfg.plant.rock.mu, false);
	check_param(out, "a", cfg.plant.rock.a, false);
	check_param(out, "b", cfg.plant.rock.b, false);
	free(out);
	rf_cleanup();
}

/* The same sweep through the spring coupling (sim.ini's): the bit
 * stick-slips on every plateau (speed std 2-108% of the mean), so rigfit
 * refuses it, names the coupling rigsim recorded and how to sweep instead
 * (before the steadiness screen rigfit fitted all 59 complete plateaus:
 * mu +10.7%, R² 0.856, and said nothing). */
static void test_spring_sweep_refused(void **state)
{
	(void)state;
	assert_int_equal(cfg.plant.sim.coupling, PLANT_COUPLING_SPRING);
	const char *plat = rf_tmp("spring.csv");
	char cmd[2048], *out, *err;
	snprintf(cmd, sizeof cmd,
		 "%s --offline -c " CONFIG " --scenario config/scenarios/sweep.scn --plateaus %s",
		 RIGSIM_BIN, plat);
	run_ok(cmd, &out);
	free(out);
	FILE *f = fopen(plat, "r");
	assert_non_null(f);
	char line[1024];
	assert_non_null(fgets(line, sizeof line, f));
	assert_non_null(fgets(line, sizeof line, f));
	assert_string_equal(line, "# plant.coupling = spring\n");
	assert_int_equal(fclose(f), 0);
	snprintf(cmd, sizeof cmd, "%s %s -c " CONFIG " --json", RIGFIT_BIN, plat);
	assert_int_equal(rf_run(cmd, &out, &err), 1);
	assert_string_equal(out, "");
	print_message("  spring coupling: %.*s\n", (int)strcspn(err, "\n"), err);
	assert_non_null(strstr(err, "too few steady plateaus"));
	assert_non_null(strstr(err, "59 of the 60 plateaus were unsteady"));
	assert_non_null(strstr(err, "dropped plateau 1 (line 5): unsteady: bit speed std 86.4% of "
				    "its mean (> 2%)"));
	assert_non_null(strstr(err, "the table's header records plant.coupling = spring"));
	assert_non_null(strstr(err, "--set plant.coupling=rigid"));
	free(out);
	free(err);
	rf_cleanup();
}

static void test_decay_identification(void **state)
{
	(void)state;
	const char *rec = rf_tmp("decay.csv");
	char cmd[2048], *out;
	snprintf(cmd, sizeof cmd,
		 "%s --offline -c " CONFIG " --scenario config/scenarios/decay.scn --out %s "
		 "--decimate 10",
		 RIGSIM_BIN, rec);
	run_ok(cmd, &out);
	free(out);
	const double c2 = cfg.plant.rig.c2_nms_rad;
	const double wn = sqrt(cfg.plant.rig.k_t_nm_rad / cfg.plant.rig.j2_kg_m2);
	const char *signal[] = { "omega2", "windup" };
	for (int s = 0; s < 2; s++) {
		snprintf(cmd, sizeof cmd, "%s decay %s -c " CONFIG " --signal %s --json", RIGFIT_BIN,
			 rec, signal[s]);
		run_ok(cmd, &out);
		double got = rf_json_num(out, NULL, "c2_nm_s_per_rad");
		double w = rf_json_num(out, NULL, "wn_rad_s");
		double sl = rf_json_num(out, NULL, "logdec_sigma_per_s");
		double wl = rf_json_num(out, NULL, "logdec_wn_rad_s");
		double c2_logdec = 2 * cfg.plant.rig.k_t_nm_rad * sl / (wl * wl);
		print_message("  %s: c2 %.6g N·m·s/rad by the fit (%+.2f%%), %.6g by the decrement "
			      "(%+.2f%%); wn %.6g rad/s (config %.6g); %d half cycles\n",
			      signal[s], got, 100 * (got / c2 - 1), c2_logdec,
			      100 * (c2_logdec / c2 - 1), w, wn,
			      (int)rf_json_num(out, NULL, "half_cycles"));
		assert_true(fabs(got / c2 - 1) < 0.10);
		assert_true(fabs(c2_logdec / c2 - 1) < 0.10);
		assert_true(fabs(w / wn - 1) < 0.01);
		assert_true(rf_json_num(out, NULL, "half_cycles") >= 20);
		free(out);
	}
	rf_cleanup();
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sweep_identification),
		cmocka_unit_test(test_spring_sweep_refused),
		cmocka_unit_test(test_decay_identification),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, setup, NULL);
}
