/*
 * test_tune_paper.c - the paper's Table 1: omega_n derived from k_t and J2
 * (field 0.791 rad/s, bench 0.500 rad/s, as built 4.01 rad/s; PHYSICS.md's
 * table), the listed values matching neither form, and the findings.
 */
#include <math.h>
#include <string.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_paper.h"

static void test_derived(void **state)
{
	(void)state;
	const struct tune_paper_col *t = tune_paper_table();
	struct tune_paper_derived d;
	const double want[TUNE_PAPER_NCOLS] = { 0.791, 0.500, 4.01 };
	for (int i = 0; i < TUNE_PAPER_NCOLS; i++) {
		tune_paper_derive(&t[i], &d);
		tf_close(d.wn_rad_s, sqrt(t[i].k_t_nm_per_rad / t[i].j2_kg_m2), 1e-15, "formula");
		tf_close(d.wn_rad_s, want[i], 0.005 * want[i], t[i].name);
		tf_close(d.wn_hz * 2 * M_PI, d.wn_rad_s, 1e-12, "Hz");
		tf_close(d.period_s * d.wn_rad_s, 2 * M_PI, 1e-12, "period");
	}
	/* the as-built bench with the field delay: omega_n t_d ~ 2.1 rad */
	tune_paper_derive(&t[2], &d);
	tf_close(d.wn_td_rad, 2.1, 0.05, "omega_n t_d as built");
	assert_true(isnan(d.listed_over_rad_s)); /* nothing listed for it */
}

static void test_listed_match_neither(void **state)
{
	(void)state;
	const struct tune_paper_col *t = tune_paper_table();
	for (int i = 0; i < 2; i++) {
		struct tune_paper_derived d;
		tune_paper_derive(&t[i], &d);
		assert_true(fabs(d.listed_over_hz - 1) > 0.1);
		assert_true(fabs(d.listed_over_rad_s - 1) > 0.1);
	}
	/* the bench's listed value is sqrt(2) times the rad/s one */
	struct tune_paper_derived d;
	tune_paper_derive(&t[1], &d);
	tf_close(d.listed_over_rad_s, sqrt(2), 0.001, "bench ratio");
}

static void test_findings(void **state)
{
	(void)state;
	char f[TUNE_PAPER_MAXFIND][TUNE_PAPER_LINE];
	const size_t n = tune_paper_findings(f, TUNE_PAPER_MAXFIND);
	assert_true(n >= 4);
	assert_non_null(strstr(f[0], "matches neither"));
	assert_non_null(strstr(f[0], "0.7912 rad/s"));
	assert_non_null(strstr(f[1], "0.5002 rad/s"));
	assert_non_null(strstr(f[1], "multiplied by 2"));
	assert_non_null(strstr(f[2], "0.011"));
	assert_non_null(strstr(f[2], "4.01 rad/s"));
	/* fewer slots than findings: truncated, never overrun */
	assert_int_equal(tune_paper_findings(f, 2), 2);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_derived),
		cmocka_unit_test(test_listed_match_neither),
		cmocka_unit_test(test_findings),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
