/*
 * rf_testlib.c - see rf_testlib.h.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/rigfit/rf_testlib.h"
#include "tests/testutil.h"

#define MAX_TMP 64

static char names[MAX_TMP][128];
static size_t ntmp;

const char *rf_tmp(const char *name)
{
	char path[128];
	snprintf(path, sizeof path, "/tmp/%s.%d.%s", program_invocation_short_name, (int)getpid(),
		 name);
	for (size_t i = 0; i < ntmp; i++)
		if (!strcmp(names[i], path))
			return names[i];
	assert_true(ntmp < MAX_TMP);
	snprintf(names[ntmp], sizeof names[ntmp], "%s", path);
	return names[ntmp++];
}

const char *rf_write(const char *name, const char *text)
{
	const char *p = rf_tmp(name);
	FILE *f = fopen(p, "w");
	assert_non_null(f);
	assert_true(fputs(text, f) >= 0);
	assert_int_equal(fclose(f), 0);
	return p;
}

void rf_cleanup(void)
{
	for (size_t i = 0; i < ntmp; i++)
		if (unlink(names[i]) < 0 && errno != ENOENT)
			print_error("cannot remove %s: %s\n", names[i], strerror(errno));
	ntmp = 0;
}

static char *slurp(const char *path)
{
	FILE *f = fopen(path, "r");
	assert_non_null(f);
	size_t cap = 1 << 16, n = 0;
	char *b = malloc(cap);
	assert_non_null(b);
	size_t got;
	while ((got = fread(b + n, 1, cap - n - 1, f)) > 0) {
		n += got;
		if (cap - n - 1 == 0) {
			cap *= 2;
			b = realloc(b, cap);
			assert_non_null(b);
		}
	}
	assert_int_equal(ferror(f), 0);
	assert_int_equal(fclose(f), 0);
	b[n] = '\0';
	return b;
}

int rf_run(const char *cmd, char **out, char **err)
{
	const char *o = rf_tmp("stdout"), *e = rf_tmp("stderr");
	char full[4096];
	int w = snprintf(full, sizeof full, "%s >%s 2>%s", cmd, o, e);
	assert_true(w > 0 && (size_t)w < sizeof full);
	int st = system(full);
	assert_true(st != -1);
	char *so = slurp(o), *se = slurp(e);
	if (out)
		*out = so;
	else
		free(so);
	if (err)
		*err = se;
	else
		free(se);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

double rf_json_num(const char *json, const char *after, const char *key)
{
	const char *from = json;
	if (after) {
		from = strstr(json, after);
		if (!from)
			fail_msg("no \"%s\" in the JSON output", after);
	}
	char pat[128];
	snprintf(pat, sizeof pat, "\"%s\": ", key);
	const char *p = strstr(from, pat);
	if (!p)
		fail_msg("no \"%s\" in the JSON output", key);
	char *end;
	double v = strtod(p + strlen(pat), &end);
	if (end == p + strlen(pat))
		fail_msg("\"%s\" is not a number in the JSON output", key);
	return v;
}
