/*
 * test_fit_ufrj.c - rigfit severity on data no model produced: the UFRJ
 * rig's 59 s of stick-slip at a 175 RPM command (../shared/data/, see its
 * README), read through a column mapping; and on rtrig's own recording,
 * where it must agree with rigsim's summary.
 *
 * The UFRJ assertions are not values tuned to rigfit's output. They are
 * (1) agreement with quantities this test computes itself from the raw
 * file by the plainest means: the SSS of the eleven back-to-back 5 s
 * windows, the TOB mean and standard deviation, and the number of cycles
 * counted as up-crossings of the mean bit speed with a 20 RPM hysteresis;
 * and (2) what the physics says about a recording whose bit stops in most
 * cycles: SSS about 1 or above (PHYSICS.md: ~1 when the bit just stops,
 * more when it stays stopped or reverses), a torque SSS below 1 because
 * the torque never changes sign in the file (checked here), and the two
 * period estimates agreeing.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/rigfit/rf_testlib.h"
#include "tests/testutil.h"

#ifndef RIGSIM_BIN
#error "RIGSIM_BIN must name the rigsim program"
#endif
#ifndef RIGFIT_BIN
#error "RIGFIT_BIN must name the rigfit program"
#endif

#define UFRJ "../shared/data/ufrj-175rpm-stickslip.csv"
#define MAXROWS 70000

struct raw {
	double t[MAXROWS], w[MAXROWS], tob[MAXROWS];
	size_t n;
};

static struct raw R;

/* The file by sscanf, independently of rigfit's reader. */
static void read_raw(void)
{
	FILE *f = fopen(UFRJ, "r");
	assert_non_null(f);
	char line[256];
	R.n = 0;
	while (fgets(line, sizeof line, f)) {
		double t, top, bit, tob, wob;
		if (sscanf(line, "%lf,%lf,%lf,%lf,%lf", &t, &top, &bit, &tob, &wob) != 5)
			continue; /* the comment and the header */
		assert_true(R.n < MAXROWS);
		R.t[R.n] = t;
		R.w[R.n] = bit;
		R.tob[R.n++] = tob;
	}
	assert_int_equal(fclose(f), 0);
}

static void test_ufrj(void **state)
{
	(void)state;
	if (access(UFRJ, R_OK) != 0) {
		print_message("  skipped: %s is absent (the shared data set is not checked out next "
			      "to this tree)\n", UFRJ);
		skip();
	}
	char cmd[2048], *out;
	const char *png = rf_tmp("ufrj.png");
	snprintf(cmd, sizeof cmd,
		 "%s severity " UFRJ " --map t_s=t_s --map omega2_rpm=bit_speed_rpm "
		 "--map omega1_rpm=top_speed_rpm --map tob_nm=tob_nm --map wob_n=wob_n --json",
		 RIGFIT_BIN);
	char *err;
	int st = rf_run(cmd, &out, &err);
	if (st != 0)
		fail_msg("%s: exit status %d: %s", cmd, st, err);
	free(err);
	double sss = rf_json_num(out, "\"sss\": {", "mean");
	double sss_min = rf_json_num(out, "\"sss\": {", "min");
	double sss_max = rf_json_num(out, "\"sss\": {", "max");
	double tsss = rf_json_num(out, "\"sss_tob\": {", "mean");
	double pzc = rf_json_num(out, NULL, "period_zc_s");
	double pzc_mean = rf_json_num(out, NULL, "period_zc_mean_s");
	double pacf = rf_json_num(out, NULL, "period_acf_s");
	double cycles = rf_json_num(out, NULL, "zc_cycles");
	double tob_m = rf_json_num(out, NULL, "tob_mean_nm");
	double tob_s = rf_json_num(out, NULL, "tob_std_nm");
	double stuck = rf_json_num(out, NULL, "stuck_frac");
	double window = rf_json_num(out, NULL, "window_s");
	print_message("  rigfit: SSS over %g s windows mean %.3f (min %.3f, max %.3f), torque SSS "
		      "%.3f, period %.3f s by zero crossings (%g cycles, mean %.3f s), %.3f s by "
		      "autocorrelation, TOB %.3f ± %.3f N·m, stuck %.1f%%\n",
		      window, sss, sss_min, sss_max, tsss, pzc, cycles, pzc_mean, pacf, tob_m, tob_s,
		      100 * stuck);
	free(out);
	assert_true(window == 5);

	read_raw();
	assert_true(R.n > 50000);
	/* the eleven back-to-back windows, directly */
	double bsum = 0, bmin = INFINITY, bmax = 0;
	int nb = 0;
	for (int k = 0; k * 5.0 + 5 <= R.t[R.n - 1] + 1e-9; k++, nb++) {
		double lo = INFINITY, hi = -INFINITY, s = 0;
		size_t c = 0;
		for (size_t i = 0; i < R.n; i++)
			if (R.t[i] >= 5.0 * k && R.t[i] < 5.0 * k + 5) {
				lo = fmin(lo, R.w[i]);
				hi = fmax(hi, R.w[i]);
				s += R.w[i];
				c++;
			}
		double b = (hi - lo) / (2 * fabs(s / (double)c));
		bsum += b;
		bmin = fmin(bmin, b);
		bmax = fmax(bmax, b);
	}
	double bmean = bsum / nb;
	/* TOB, cycles */
	double m = 0, tm = 0, tmin = INFINITY;
	for (size_t i = 0; i < R.n; i++) {
		m += R.w[i] / (double)R.n;
		tm += R.tob[i] / (double)R.n;
		tmin = fmin(tmin, R.tob[i]);
	}
	double tv = 0;
	for (size_t i = 0; i < R.n; i++)
		tv += (R.tob[i] - tm) * (R.tob[i] - tm);
	double ts = sqrt(tv / (double)(R.n - 1));
	int ups = 0, armed = 0;
	for (size_t i = 0; i < R.n; i++) {
		if (R.w[i] < m - 20)
			armed = 1;
		else if (armed && R.w[i] > m + 20) {
			ups++;
			armed = 0;
		}
	}
	double span = R.t[R.n - 1] - R.t[0];
	print_message("  direct: %d block windows SSS mean %.3f (min %.3f, max %.3f); TOB %.3f ± "
		      "%.3f N·m, min %.3f; %d up-crossings of the mean %.1f RPM: %.3f s each\n",
		      nb, bmean, bmin, bmax, tm, ts, tmin, ups, m, span / ups);
	/* (1) agreement with the direct figures */
	assert_int_equal(nb, 11);
	assert_true(fabs(sss / bmean - 1) < 0.10);   /* sliding vs back-to-back windows */
	assert_true(sss_min <= bmin && sss_max >= bmax);
	assert_true(fabs(tob_m / tm - 1) < 1e-6 && fabs(tob_s / ts - 1) < 1e-6);
	assert_true(fabs(cycles / ups - 1) < 0.15);
	assert_true(fabs(pzc_mean / (span / ups) - 1) < 0.15);
	/* (2) physics of a recording whose bit stops */
	assert_true(stuck > 0.02);
	assert_true(sss > 1.0 && sss < 3.0);
	assert_true(tmin > 0);                       /* TOB keeps its sign ... */
	assert_true(tsss > 0.1 && tsss < 1.0);       /* ... so (max - min) < 2 mean */
	assert_true(fabs(pacf / pzc - 1) < 0.2);      /* the two period estimates agree */
	assert_true(tob_s / tob_m > 0.1);             /* stick-slip swings the torque */
	/* the plot */
	snprintf(cmd, sizeof cmd, "%s severity " UFRJ " --map omega2_rpm=bit_speed_rpm --png %s",
		 RIGFIT_BIN, png);
	st = rf_run(cmd, &out, &err);
	if (st == 1 && strstr(err, "not found (install gnuplot-nox)"))
		print_message("  gnuplot is not installed: the plot is not checked\n");
	else if (st != 0)
		fail_msg("%s: exit status %d: %s", cmd, st, err);
	else
		assert_int_equal(access(png, R_OK), 0);
	free(out);
	free(err);
	rf_cleanup();
}

/* rtrig's own recording, the true columns: the same SSS as rigsim's summary. */
static void test_agrees_with_rigsim(void **state)
{
	(void)state;
	const char *scn = rf_write("ss.scn", "0 set wob_n=50 top_rpm=100\n0 mode wob\n30 end\n");
	const char *rec = rf_tmp("ss.csv");
	char cmd[2048], *sim, *fit;
	snprintf(cmd, sizeof cmd, "%s --offline -c config/sim.ini --scenario %s --out %s --json",
		 RIGSIM_BIN, scn, rec);
	assert_int_equal(rf_run(cmd, &sim, NULL), 0);
	snprintf(cmd, sizeof cmd, "%s severity %s --truth -c config/sim.ini --json", RIGFIT_BIN, rec);
	assert_int_equal(rf_run(cmd, &fit, NULL), 0);
	double want = rf_json_num(sim, NULL, "sss"), want_max = rf_json_num(sim, NULL, "sss_max");
	double got = rf_json_num(fit, "\"sss\": {", "mean");
	double got_max = rf_json_num(fit, "\"sss\": {", "max");
	print_message("  rigsim summary SSS %.6f (max %.6f), rigfit %.6f (max %.6f)\n", want,
		      want_max, got, got_max);
	assert_true(want > 0.3); /* stick-slip has developed */
	assert_true(fabs(got / want - 1) < 1e-4);
	assert_true(fabs(got_max / want_max - 1) < 1e-4);
	free(sim);
	free(fit);
	rf_cleanup();
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ufrj),
		cmocka_unit_test(test_agrees_with_rigsim),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
