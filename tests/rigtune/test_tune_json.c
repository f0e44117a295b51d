/*
 * test_tune_json.c - rigtune's JSON writer produces valid JSON whatever the
 * values (escapes, non-finite numbers as null, nesting), read back by the
 * test's own strict reader (json_min), which is itself checked on invalid
 * documents.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigtune/json_min.h"
#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_json.h"

static void test_writer(void **state)
{
	(void)state;
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	assert_non_null(f);
	struct tune_json j;
	tune_json_begin(&j, f);
	tune_json_str(&j, "text", "a \"quoted\" \\ back\nline\ttab \x01");
	tune_json_num(&j, "pi", M_PI);
	tune_json_num(&j, "inf", INFINITY);
	tune_json_num(&j, "nan", NAN);
	tune_json_num(&j, "neg_zero", -0.0);
	tune_json_int(&j, "n", -42);
	tune_json_bool(&j, "yes", true);
	tune_json_obj(&j, "inner");
	tune_json_arr(&j, "list");
	tune_json_num(&j, NULL, 1.5);
	tune_json_obj(&j, NULL);
	tune_json_num(&j, "x", 2e-300);
	tune_json_obj_end(&j);
	tune_json_arr_end(&j);
	tune_json_obj(&j, "empty");
	tune_json_obj_end(&j);
	tune_json_arr(&j, "open"); /* left open: tune_json_end closes it */
	tune_json_end(&j);
	assert_int_equal(fclose(f), 0);
	if (!json_valid(buf)) {
		print_error("invalid JSON:\n%s\n", buf);
		fail();
	}
	double v;
	bool b;
	char s[64];
	assert_true(json_number(buf, "pi", &v));
	tf_close(v, M_PI, 1e-9, "pi");
	assert_true(json_is_null(buf, "inf"));
	assert_true(json_is_null(buf, "nan"));
	assert_true(json_number(buf, "neg_zero", &v) && v == 0.0);
	assert_true(json_number(buf, "n", &v) && v == -42);
	assert_true(json_bool(buf, "yes", &b) && b);
	assert_true(json_number(buf, "inner.list.0", &v) && v == 1.5);
	assert_true(json_number(buf, "inner.list.1.x", &v) && v == 2e-300);
	assert_false(json_number(buf, "inner.list.2", &v));
	assert_false(json_number(buf, "missing", &v));
	assert_true(json_string(buf, "text", s, sizeof s));
	assert_non_null(strstr(s, "\"quoted\""));
	free(buf);
}

static void test_reader_rejects(void **state)
{
	(void)state;
	const char *bad[] = { "",         "{",           "{\"a\":}",   "{\"a\":1,}",
			      "[1 2]",    "{\"a\":NaN}", "{\"a\":01}", "{\"a\":.5}",
			      "\"\x01\"", "{\"a\":1} x", "{a:1}" };
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
		assert_false(json_valid(bad[i]));
	assert_true(json_valid(" {\"a\": [1, -2.5e3, true, null, \"x\\u00e9\"]} "));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_writer),
		cmocka_unit_test(test_reader_rejects),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
