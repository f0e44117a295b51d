/*
 * test_fit_steady.c - the plateau table's steadiness screen, through the
 * rigfit program: a table mixing steady plateaus of the law with
 * stick-slip ones (bit-speed std 80% of the mean, mean TOB 40% above the
 * law, as a spring-coupled sweep gives) is fitted to the steady ones only,
 * recovering the law, with every unsteady plateau named (the limit is
 * --recording's 2%: 2.5% is dropped, 1.5% kept; --speed-tol moves it) and
 * counted in the JSON; the same table with nothing judged unsteady
 * (--speed-tol 1) gives a wrong mu, so the screen is what makes the law
 * right; a table of only unsteady plateaus is refused (exit 1) with the
 * likely cause and its fix, naming the spring coupling its header
 * records; a spring coupling in the header is warned about even when
 * every plateau is steady; a table without omega2_std_rad_s is fitted
 * with a warning that steadiness was not judged.
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigfit/rf_testlib.h"
#include "tests/testutil.h"

#ifndef RIGFIT_BIN
#error "RIGFIT_BIN must name the rigfit program"
#endif

#define MU 0.07
#define A 0.6
#define B -0.49
#define RPM0 5.0
#define RAD_S_PER_RPM (2 * M_PI / 60)

static double law(double wob_n, double rpm)
{
	return MU * pow(wob_n, A) * pow(rpm, B) * (1 - exp(-rpm / RPM0));
}

struct table {
	char text[16384];
	size_t len;
	int id;
};

static void begin(struct table *t, const char *preamble, bool with_std)
{
	t->len = (size_t)snprintf(t->text, sizeof t->text, "%s%s", preamble,
				  with_std ? "plateau,wob_n,omega2_rad_s,omega2_std_rad_s,tob_nm,"
					     "tob_std_nm,n_load,complete\n"
					   : "plateau,wob_n,omega2_rad_s,tob_nm,tob_std_nm,n_load,"
					     "complete\n");
	t->id = 0;
}

/* One plateau at wob_n and rpm: its bit-speed std rel_std of the mean
 * (< 0: no std column), its mean TOB the law's times tob_factor, with a
 * deterministic scatter of +-0.1% (so the fit has residuals). */
static void add(struct table *t, double wob_n, double rpm, double rel_std, double tob_factor)
{
	double w = rpm * RAD_S_PER_RPM;
	double tob = law(wob_n, rpm) * tob_factor * (1 + 0.001 * ((t->id * 7) % 5 - 2) / 2.0);
	size_t room = sizeof t->text - t->len;
	int n = rel_std >= 0
			? snprintf(t->text + t->len, room, "%d,%g,%.9g,%.9g,%.9g,0.002,3000,1\n",
				   t->id, wob_n, w, rel_std * w, tob)
			: snprintf(t->text + t->len, room, "%d,%g,%.9g,%.9g,0.002,3000,1\n", t->id,
				   wob_n, w, tob);
	assert_true(n > 0 && (size_t)n < room);
	t->len += (size_t)n;
	t->id++;
}

/* 20 steady plateaus of the law: 4 WOBs x 5 speeds, speed std 0.2%. */
static void add_steady(struct table *t)
{
	for (int i = 0; i < 4; i++)
		for (int j = 0; j < 5; j++)
			add(t, 20 + 25 * i, 150 + 100 * j, 0.002, 1);
}

/* 8 stick-slip plateaus: low speeds, speed std 80%, TOB 40% above the law. */
static void add_unsteady(struct table *t)
{
	for (int i = 0; i < 4; i++)
		for (int j = 0; j < 2; j++)
			add(t, 20 + 25 * i, 50 + 50 * j, 0.80, 1.4);
}

static int run_fit(const char *path, const char *opts, char **out, char **err)
{
	char cmd[2048];
	snprintf(cmd, sizeof cmd, "%s %s --rpm0 %g %s", RIGFIT_BIN, path, RPM0, opts);
	return rf_run(cmd, out, err);
}

static void expect_in(const char *what, const char *text, const char *want)
{
	if (!strstr(text, want))
		fail_msg("%s lacks \"%s\":\n%s", what, want, text);
}

static double param(const char *json, const char *name)
{
	char key[32];
	snprintf(key, sizeof key, "\"%s\": {", name);
	return rf_json_num(json, key, "value");
}

static void test_unsteady_dropped_law_right(void **state)
{
	(void)state;
	struct table t;
	begin(&t, "# sweep plateaus, some stick-slipping\n", true);
	add_unsteady(&t);   /* ids 0-7, lines 3-10 */
	add_steady(&t);     /* ids 8-27 */
	add(&t, 60, 320, 0.025, 1.4); /* id 28, line 31: just above the limit */
	add(&t, 60, 380, 0.015, 1);   /* id 29, line 32: just below, a law point */
	const char *p = rf_write("mixed.csv", t.text);
	char *out, *err;
	assert_int_equal(run_fit(p, "", &out, &err), 0);
	for (int id = 0; id < 8; id++) {
		char want[160];
		snprintf(want, sizeof want, "dropped plateau %d (line %d): unsteady: bit speed std "
			 "80%% of its mean (> 2%%)", id, id + 3);
		expect_in("the report", out, want);
	}
	expect_in("the report", out, "dropped plateau 28 (line 31): unsteady: bit speed std 2.5% "
		  "of its mean (> 2%)");
	expect_in("the report", out, "30 plateaus, 21 kept, 9 dropped");
	expect_in("the report", out, "9 dropped as unsteady");
	expect_in("the warning", err, "9 of 30 plateaus dropped as unsteady");
	expect_in("the warning", err, "--set plant.coupling=rigid");
	free(out);
	free(err);
	/* the law from the steady ones, and the counts in the JSON */
	assert_int_equal(run_fit(p, "--json", &out, &err), 0);
	print_message("  steady plateaus only: mu %.6g, a %.6g, b %.6g\n", param(out, "mu"),
		      param(out, "a"), param(out, "b"));
	assert_true(fabs(param(out, "mu") / MU - 1) < 0.005);
	assert_true(fabs(param(out, "a") / A - 1) < 0.005);
	assert_true(fabs(param(out, "b") / B - 1) < 0.005);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_kept"), 21);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_dropped"), 9);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unsteady"), 9);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unjudged"), 0);
	assert_true(fabs(rf_json_num(out, NULL, "speed_tol") - 0.02) < 1e-12);
	expect_in("the JSON", out, "\"coupling\": null");
	expect_in("the JSON", out, "\"why\": \"unsteady: bit speed std 80% of its mean (> 2%)\"");
	free(out);
	free(err);
	/* --speed-tol moves the limit: the 2.5% plateau is kept at 3% */
	assert_int_equal(run_fit(p, "--json --speed-tol 0.03", &out, &err), 0);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unsteady"), 8);
	free(out);
	free(err);
	/* the control: nothing judged unsteady, the stick-slip plateaus pull mu off */
	assert_int_equal(run_fit(p, "--json --speed-tol 1", &out, &err), 0);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unsteady"), 0);
	print_message("  every plateau fitted: mu %.6g (%+.1f%%)\n", param(out, "mu"),
		      100 * (param(out, "mu") / MU - 1));
	assert_true(fabs(param(out, "mu") / MU - 1) > 0.05);
	free(out);
	free(err);
	rf_cleanup();
}

static void test_only_unsteady_refused(void **state)
{
	(void)state;
	static const struct {
		const char *preamble, *cause;
	} cases[] = {
		{ "", "the bit stick-slipped on them, as it does through a spring coupling: sweep "
		      "with the rigid coupling (--set plant.coupling=rigid on the emulated rig, the "
		      "spring swapped for the rigid coupling on the hardware rig)" },
		{ "# sweep plateaus from a test\n# plant.coupling = spring\n",
		  "the table's header records plant.coupling = spring, and a sweep through the "
		  "torsion spring stick-slips; sweep with the rigid coupling (--set "
		  "plant.coupling=rigid on the emulated rig, the spring swapped for the rigid "
		  "coupling on the hardware rig)" },
	};
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		struct table t;
		begin(&t, cases[c].preamble, true);
		add_unsteady(&t);
		add_unsteady(&t);
		const char *p = rf_write("unsteady.csv", t.text);
		int line0 = 2 + (cases[c].preamble[0] ? 2 : 0);
		char *out, *err;
		assert_int_equal(run_fit(p, "", &out, &err), 1);
		assert_string_equal(out, ""); /* no report for a fit that was refused */
		char want[256];
		snprintf(want, sizeof want, "rigfit: %s: too few steady plateaus: 0 usable plateaus: "
			 "at least 4 are needed", p);
		expect_in("the refusal", err, want);
		for (int id = 0; id < 16; id++) {
			snprintf(want, sizeof want, "dropped plateau %d (line %d): unsteady: bit speed "
				 "std 80%% of its mean (> 2%%)", id, id + line0);
			expect_in("the refusal", err, want);
		}
		expect_in("the refusal", err, "16 of the 16 plateaus were unsteady");
		expect_in("the refusal", err, cases[c].cause);
		free(out);
		free(err);
		/* the same with --json: refused the same way, no JSON */
		assert_int_equal(run_fit(p, "--json", &out, &err), 1);
		assert_string_equal(out, "");
		expect_in("the refusal", err, cases[c].cause);
		free(out);
		free(err);
	}
	rf_cleanup();
}

static void test_spring_header_warned(void **state)
{
	(void)state;
	struct table t;
	begin(&t, "# sweep plateaus from a test\n# plant.coupling = spring\n", true);
	add_steady(&t);
	const char *p = rf_write("spring.csv", t.text);
	char *out, *err;
	assert_int_equal(run_fit(p, "--json", &out, &err), 0);
	expect_in("the JSON", out, "\"coupling\": \"spring\"");
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unsteady"), 0);
	char want[256];
	snprintf(want, sizeof want, "rigfit: warning: %s: its header records plant.coupling = "
		 "spring", p);
	expect_in("the warning", err, want);
	expect_in("the warning", err, "--set plant.coupling=rigid");
	free(out);
	free(err);
	/* a rigid coupling in the header: no warning */
	begin(&t, "# plant.coupling = rigid\n", true);
	add_steady(&t);
	p = rf_write("rigid.csv", t.text);
	assert_int_equal(run_fit(p, "", &out, &err), 0);
	expect_in("the report", out, "coupling: rigid");
	assert_string_equal(err, "");
	free(out);
	free(err);
	rf_cleanup();
}

static void test_no_speed_std_warned(void **state)
{
	(void)state;
	struct table t;
	begin(&t, "", false);
	for (int i = 0; i < 4; i++)
		for (int j = 0; j < 5; j++)
			add(&t, 20 + 25 * i, 150 + 100 * j, -1, 1);
	const char *p = rf_write("nostd.csv", t.text);
	char *out, *err;
	assert_int_equal(run_fit(p, "--json", &out, &err), 0);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unjudged"), 20);
	assert_int_equal((int)rf_json_num(out, NULL, "plateaus_unsteady"), 0);
	char want[256];
	snprintf(want, sizeof want, "rigfit: warning: %s: 20 kept plateaus have no "
		 "omega2_std_rad_s: their steadiness is not judged", p);
	expect_in("the warning", err, want);
	free(out);
	free(err);
	rf_cleanup();
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_unsteady_dropped_law_right),
		cmocka_unit_test(test_only_unsteady_refused),
		cmocka_unit_test(test_spring_header_warned),
		cmocka_unit_test(test_no_speed_std_warned),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
