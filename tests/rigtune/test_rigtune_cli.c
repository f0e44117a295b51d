/*
 * test_rigtune_cli.c - the rigtune program itself (build/bin/rigtune, path
 * compiled in as RIGTUNE_BIN): the textbook margins through `rigtune
 * margins --json`, the design case's `--json` output parsed into the
 * fields the mitigation test reads (recommended.exists,
 * recommended.k_n_s2_per_rad, recommended.zc_per_s) and re-checked with
 * `rigtune check`, exit codes and error messages, --help on every verb,
 * and the plots (a missing gnuplot fails the plot only: the CSV is written).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/rigtune/json_min.h"
#include "tests/rigtune/rigtune_exec.h"
#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"

#ifndef RIGTUNE_BIN
#error "RIGTUNE_BIN must name the rigtune binary"
#endif

#define OUT_MAX (1 << 20)

static char dir[64];
static char out[OUT_MAX], err[OUT_MAX];

/* Runs rigtune with args (NULL-terminated); gnuplot overrides
 * RIGTUNE_GNUPLOT when not NULL. Returns the exit status. */
static int run(const char *gnuplot, const char *const *args)
{
	return rx_run(RIGTUNE_BIN, dir, gnuplot, args, out, err, OUT_MAX);
}

static void expect_num(const char *path, double want, double tol)
{
	double v;
	if (!json_number(out, path, &v)) {
		print_error("%s: not a number in\n%s\n", path, out);
		fail();
	}
	tf_close(v, want, tol, path);
}

static void test_margins_textbook(void **state)
{
	(void)state;
	const char *a1[] = { "margins", "--num", "24", "--den", "1 6 11 6", "--json", NULL };
	assert_int_equal(run(NULL, a1), 0);
	assert_true(json_valid(out));
	expect_num("gain_margin", 2.50, 0.005);
	expect_num("w_gain_margin_rad_s", 3.32, 0.005);
	expect_num("phase_margin_deg", 35.4, 0.05);
	expect_num("w_phase_margin_rad_s", 2.06, 0.005);
	const char *a2[] = { "margins", "--num", "24",     "--den", "1 6 11 6",
			     "--delay", "0.1",   "--json", NULL };
	assert_int_equal(run(NULL, a2), 0);
	expect_num("phase_margin_deg", 23.6, 0.05);
	expect_num("w_phase_margin_rad_s", 2.06, 0.005);
	const char *a3[] = { "margins", "--num=1", "--den=1 2 1 0", "--json", NULL };
	assert_int_equal(run(NULL, a3), 0);
	expect_num("gain_margin", 2.00, 0.005);
	expect_num("w_gain_margin_rad_s", 1.00, 0.005);
	expect_num("phase_margin_deg", 21.4, 0.05);
	expect_num("w_phase_margin_rad_s", 0.68, 0.005);
	/* the text form carries the same numbers */
	const char *a4[] = { "margins", "--num", "24", "--den", "1 6 11 6", NULL };
	assert_int_equal(run(NULL, a4), 0);
	assert_non_null(strstr(out, "gain margin   2.5 "));
	assert_non_null(strstr(out, "at 3.317 rad/s"));
}

static void test_design_json(void **state)
{
	(void)state;
	const char *a[] = { "-c",     "config/sim.ini",
			    "--set",  "telemetry.hold=true",
			    "--set",  "telemetry.hold_period_s=0.25",
			    "--set",  "telemetry.delay=direct",
			    "--set",  "telemetry.delay_s=0.5172",
			    "--set",  "telemetry.axial_delay=off",
			    "--json", NULL };
	assert_int_equal(run(NULL, a), 0);
	if (!json_valid(out)) {
		print_error("invalid JSON:\n%s\n", out);
		fail();
	}
	bool exists;
	double k, zc, v;
	assert_true(json_bool(out, "recommended.exists", &exists));
	assert_true(exists);
	assert_true(json_number(out, "recommended.k_n_s2_per_rad", &k));
	assert_true(json_number(out, "recommended.zc_per_s", &zc));
	assert_true(json_number(out, "recommended.exact.gain_margin_up", &v) && v >= 2.0);
	assert_true(json_number(out, "recommended.exact.gain_margin_down", &v) && v >= 2.0);
	assert_true(json_number(out, "recommended.decay_rate_per_s", &v) && v > 0.0);
	expect_num("operating_point.wob_n", 50, 1e-9);
	expect_num("operating_point.rpm", 100, 0.01);
	expect_num("linearisation.poles.0.re_per_s", 0.118, 0.001);
	expect_num("linearisation.poles.0.im_rad_s", 4.01, 0.005);
	expect_num("loop.hold_s", 0.25, 1e-12);
	expect_num("loop.t_d_s", 0.5172, 1e-12);
	expect_num("loop.t_a_s", 0, 0);
	/* the same design through `check`: stable, exit 0 */
	char ks[32], zs[32];
	snprintf(ks, sizeof ks, "%.9g", k);
	snprintf(zs, sizeof zs, "%.9g", zc);
	const char *c[] = { "check",
			    ks,
			    zs,
			    "-c",
			    "config/sim.ini",
			    "--set",
			    "telemetry.hold=true",
			    "--set",
			    "telemetry.delay=direct",
			    "--json",
			    NULL };
	assert_int_equal(run(NULL, c), 0);
	bool stable;
	assert_true(json_bool(out, "design.stable", &stable) && stable);
	/* an unstable design: exit 1 */
	const char *u[] = { "check",
			    "1",
			    "1",
			    "--set",
			    "telemetry.hold=true",
			    "--set",
			    "telemetry.delay=direct",
			    NULL };
	assert_int_equal(run(NULL, u), 1);
	assert_non_null(strstr(out, "verdict: UNSTABLE"));
}

static void test_errors(void **state)
{
	(void)state;
	char ini[96];
	snprintf(ini, sizeof ini, "%s/bad.ini", dir);
	FILE *f = fopen(ini, "w");
	assert_non_null(f);
	fprintf(f, "; a bad file\n[rig]\nk_t_nm_per_rad = 0.1772\nj2_kg_m2 = heavy\n");
	assert_int_equal(fclose(f), 0);
	const char *a[] = { "-c", ini, NULL };
	assert_int_equal(run(NULL, a), 2);
	char want[160];
	snprintf(want, sizeof want, "rigtune: %s:4: rig.j2_kg_m2: expected", ini);
	if (strncmp(err, want, strlen(want)) != 0) {
		print_error("stderr \"%s\", want it to start \"%s\"\n", err, want);
		fail();
	}
	unlink(ini);
	const char *b[] = { "frobnicate", NULL };
	assert_int_equal(run(NULL, b), 2);
	assert_non_null(strstr(err, "unknown verb"));
	const char *c[] = { "region", "--num", "1", NULL };
	assert_int_equal(run(NULL, c), 2);
	const char *d[] = { "check", "1", NULL };
	assert_int_equal(run(NULL, d), 2);
	const char *e[] = { "margins", "--num", "1 0 0", "--den", "1 1", "--delay", "1", NULL };
	assert_int_equal(run(NULL, e), 2);
	const char *g[] = { "--set", "control.wob_setpoint_n=oops", NULL };
	assert_int_equal(run(NULL, g), 2);
	assert_non_null(strstr(err, "--set control.wob_setpoint_n"));
	/* a gain beyond any use: the path's point cap, said as such (it was
	 * reported as running out of memory) */
	const char *h[] = { "-c", "config/sim.ini", "check", "2e4", "1", NULL };
	assert_int_equal(run(NULL, h), 1);
	assert_non_null(strstr(err, "the frequency response needs over"));
	assert_non_null(strstr(err, "try a smaller |K|"));
	assert_null(strstr(err, "out of memory"));
}

static void test_help(void **state)
{
	(void)state;
	const char *verbs[] = { "summary", "check",   "region",  "envelope",
				"bode",    "nyquist", "margins", "paper" };
	for (size_t i = 0; i < sizeof verbs / sizeof verbs[0]; i++) {
		const char *a[] = { verbs[i], "--help", NULL };
		assert_int_equal(run(NULL, a), 0);
		assert_non_null(strstr(out, "usage: rigtune"));
	}
	const char *h[] = { "--help", NULL };
	assert_int_equal(run(NULL, h), 0);
	assert_non_null(strstr(out, "verbs:"));
	const char *p[] = { "paper", "--json", NULL };
	assert_int_equal(run(NULL, p), 0);
	assert_true(json_valid(out));
	expect_num("columns.2.wn_rad_s", 4.01, 0.01);
}

static bool exists(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0 && st.st_size > 0;
}

static void test_plots(void **state)
{
	(void)state;
	char prefix[96], csv[128], png[128], gp[128], bnd[128];
	snprintf(prefix, sizeof prefix, "%s/env", dir);
	snprintf(csv, sizeof csv, "%s.csv", prefix);
	snprintf(png, sizeof png, "%s.png", prefix);
	snprintf(gp, sizeof gp, "%s.gp", prefix);
	snprintf(bnd, sizeof bnd, "%s-boundary.csv", prefix);
	const char *a[] = { "envelope", "-o",          prefix,     "--wob-range",
			    "20:80:4",  "--rpm-range", "50:400:8", NULL };
	assert_int_equal(run("/nonexistent/gnuplot", a), 1);
	assert_non_null(strstr(err, "not found"));
	assert_true(exists(csv));
	assert_true(exists(bnd));
	assert_false(exists(png));
	/* with gnuplot (a build dependency, mk/deps.sh): the PNG is written */
	assert_int_equal(run(NULL, a), 0);
	assert_true(exists(png));
	unsigned char sig[8] = { 0 };
	FILE *f = fopen(png, "rb");
	assert_non_null(f);
	assert_int_equal(fread(sig, 1, 8, f), 8);
	fclose(f);
	assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
	unlink(csv);
	unlink(png);
	unlink(gp);
	unlink(bnd);
}

static int make_dir(void **state)
{
	(void)state;
	snprintf(dir, sizeof dir, "/tmp/rigtune-test-XXXXXX");
	return mkdtemp(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
	(void)state;
	return rmdir(dir) == 0 ? 0 : -1;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_margins_textbook),
		cmocka_unit_test(test_design_json),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_help),
		cmocka_unit_test(test_plots),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
