/*
 * test_cfg_docs.c - config/rig.ini and config/sim.ini document every key of
 * every program's schema: each key is set in its section of BOTH files, and
 * its comment block states, in the form the files use (cfg_write's
 * "; doc (unit); range lo..hi; default x", or sim.ini's "doc unit,
 * default x, range lo..hi"):
 *  - the unit: the schema's unit string as a token, after '(' or a blank and
 *    before ')', ',' or ';' (keys without a unit: nothing to find);
 *  - the default: "default " and the schema's default text exactly, followed
 *    by a separator ("default (required)" for a key without one; for an
 *    empty default "default" alone or "default empty"); or, in a block
 *    shared by several keys, "defaults " and a list holding that text;
 *  - the range: for numbers "range A..B" with A and B read as the loader
 *    reads the key's values (strtod; strtol base 0 for integers, so
 *    "0..0777" is 0..511) and equal to the schema's min and max; for
 *    enumerations "one of " and every choice in the schema's order, ", "
 *    between; booleans and strings have none.
 * A key's comment block is the ';' lines right above it; keys on lines that
 * follow one another with no comment between share the block above the
 * first of them (sim.ini documents e.g. [rtloop]'s four *_period_s so).
 * Every missing or wrong item of both files is listed before it fails.
 * RTRIG_RIG_INI and RTRIG_SIM_INI name other files to judge.
 *
 * Which keys belong in which file: every program (rigsim, rtloop, the four
 * drivers, rtctl, rigtune, rigfit) loads the same schema list,
 * offline_schemas() (rtloop's rtl_schemas() returns it), so every key is
 * read from either file, and struct cfg_key carries nothing that would tie
 * a key to the emulated or the hardware rig. The rule derived from that is
 * "every key in both files", with no exception: rig.ini documents
 * [emulator] too (its header says the section is rigsim's and unused on the
 * hardware rig). test_schema_list_is_every_table checks the premise: the
 * list holds exactly the tables the modules declare.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testutil.h"
#include "tools/rigsim/offline.h"

#define MAX_LINES 4096
#define REPORT_MAX (64 * 1024)

struct ini_text {
	const char *path;
	char *line[MAX_LINES];
	int n;
};

static void read_lines(struct ini_text *t, const char *path)
{
	t->path = path;
	t->n = 0;
	FILE *f = fopen(path, "r");
	if (!f)
		print_error("cannot open %s (run from the repository root)\n", path);
	assert_non_null(f);
	char *buf = NULL;
	size_t cap = 0;
	ssize_t len;
	while ((len = getline(&buf, &cap, f)) >= 0) {
		assert_true(t->n < MAX_LINES);
		while (len > 0 && (buf[len - 1] == '\n' || buf[len - 1] == '\r'))
			buf[--len] = '\0';
		t->line[t->n] = strdup(buf);
		assert_non_null(t->line[t->n]);
		t->n++;
	}
	free(buf);
	assert_int_equal(ferror(f), 0);
	fclose(f);
	assert_true(t->n > 0);
}

static void free_lines(struct ini_text *t)
{
	for (int i = 0; i < t->n; i++)
		free(t->line[i]);
	t->n = 0;
}

/* The line that sets section.key ("key = value" inside "[section]"), or -1. */
static int key_line(const struct ini_text *t, const char *section, const char *key)
{
	bool in = false;
	const size_t kl = strlen(key), sl = strlen(section);
	for (int i = 0; i < t->n; i++) {
		const char *l = t->line[i];
		if (l[0] == '[') {
			in = !strncmp(l + 1, section, sl) && l[1 + sl] == ']';
			continue;
		}
		if (!in || strncmp(l, key, kl))
			continue;
		const char *p = l + kl;
		while (*p == ' ' || *p == '\t')
			p++;
		if (*p == '=')
			return i;
	}
	return -1;
}

/* True when line l sets a key (not a comment, section or blank line). */
static bool is_key_line(const char *l)
{
	return l[0] && l[0] != ';' && l[0] != '[' && !isspace((unsigned char)l[0]) &&
	       strchr(l, '=');
}

/* The comment block of the key on line `at` (the ';' lines above it, or
 * above the first of the key lines it directly follows), without their
 * "; ", joined by one blank, runs of blanks collapsed. */
static void comment_above(const struct ini_text *t, int at, char *out, size_t n)
{
	while (at > 0 && is_key_line(t->line[at - 1]))
		at--;
	int first = at;
	while (first > 0 && t->line[first - 1][0] == ';')
		first--;
	size_t o = 0;
	out[0] = '\0';
	for (int i = first; i < at; i++) {
		for (const char *p = t->line[i] + 1; *p && o + 1 < n; p++) {
			const bool blank = isspace((unsigned char)*p);
			if (blank && (o == 0 || out[o - 1] == ' '))
				continue;
			out[o++] = blank ? ' ' : *p;
		}
		if (o > 0 && out[o - 1] != ' ' && o + 1 < n)
			out[o++] = ' ';
	}
	while (o > 0 && out[o - 1] == ' ')
		o--;
	out[o] = '\0';
}

static bool ends_token(char c, const char *seps)
{
	return c == '\0' || strchr(seps, c) != NULL;
}

/* True when text holds word with a character of `before` (or the start)
 * ahead of it and one of `after` (or the end) behind it. */
static bool has_token(const char *text, const char *word, const char *before, const char *after)
{
	const size_t wl = strlen(word);
	for (const char *p = strstr(text, word); p; p = strstr(p + 1, word))
		if ((p == text || strchr(before, p[-1])) && ends_token(p[wl], after))
			return true;
	return false;
}

static bool has_unit(const char *c, const struct cfg_key *k)
{
	return !*k->unit || has_token(c, k->unit, "( ", "),;");
}

static bool has_default(const char *c, const struct cfg_key *k)
{
	char want[512];
	if (k->def && !*k->def)
		return has_token(c, "default", " ", ",;") || has_token(c, "default empty", " ", ",; )");
	snprintf(want, sizeof want, "default %s", k->def ? k->def : "(required)");
	if (has_token(c, want, " ", ",; )"))
		return true;
	/* a shared block: "defaults A (these keys), B (those)", up to the ';' or
	 * the range that ends the clause */
	const char *d = k->def ? strstr(c, "defaults ") : NULL;
	if (!d)
		return false;
	char list[512];
	snprintf(list, sizeof list, "%s", d + strlen("defaults"));
	char *stop = strstr(list, "range ");
	if (stop)
		*stop = '\0';
	if ((stop = strchr(list, ';')))
		*stop = '\0';
	return has_token(list, k->def, " ", ",; )");
}

/* A bound of a range as the loader reads the key's values; false unless
 * the whole of s is the number. */
static bool read_bound(const char *s, enum cfg_type type, double *v)
{
	char *end;
	if (type == CFG_INT)
		*v = (double)strtol(s, &end, 0);
	else
		*v = strtod(s, &end);
	return end != s && *end == '\0';
}

static bool has_range(const char *c, const struct cfg_key *k)
{
	if (k->type == CFG_DOUBLE || k->type == CFG_INT) {
		for (const char *p = strstr(c, "range "); p; p = strstr(p + 1, "range ")) {
			/* "A..B": A is cut at the "..", which strtod would read into
			 * ("0..1" reads as 0. then .1) */
			const char *a = p + 6, *dots = strstr(a, "..");
			char as[64], bs[64];
			if (!dots || dots == a || (size_t)(dots - a) >= sizeof as)
				continue;
			memcpy(as, a, (size_t)(dots - a));
			as[dots - a] = '\0';
			const char *b = dots + 2;
			size_t bl = 0;
			while (!ends_token(b[bl], ",; )") && bl + 1 < sizeof bs)
				bl++;
			memcpy(bs, b, bl);
			bs[bl] = '\0';
			double lo, hi;
			if (read_bound(as, k->type, &lo) && read_bound(bs, k->type, &hi) &&
			    lo == k->min && hi == k->max)
				return true;
		}
		return false;
	}
	if (k->type == CFG_ENUM) {
		char want[512];
		size_t o = (size_t)snprintf(want, sizeof want, "one of ");
		for (int i = 0; k->choices[i] && o < sizeof want; i++)
			o += (size_t)snprintf(want + o, sizeof want - o, "%s%s", i ? ", " : "",
					      k->choices[i]);
		return o < sizeof want && has_token(c, want, " ", ",; )");
	}
	return true; /* CFG_BOOL, CFG_STRING: no range */
}

static void range_text(const struct cfg_key *k, char *buf, size_t n)
{
	if (k->type == CFG_DOUBLE || k->type == CFG_INT)
		snprintf(buf, n, "range %.17g..%.17g", k->min, k->max);
	else if (k->type == CFG_ENUM) {
		size_t o = (size_t)snprintf(buf, n, "\"one of");
		for (int i = 0; k->choices[i] && o < n; i++)
			o += (size_t)snprintf(buf + o, n - o, "%s %s", i ? "," : "", k->choices[i]);
		if (o < n)
			snprintf(buf + o, n - o, "\"");
	}
	else
		snprintf(buf, n, "-");
}


static char report[REPORT_MAX];
static size_t report_len;

/* One line of the report: "FILE: section.key: what". */
static void note(const char *path, const struct cfg_key *k, const char *what)
{
	if (report_len + 1 < sizeof report)
		report_len += (size_t)snprintf(report + report_len, sizeof report - report_len,
					       "%s: %s.%s: %s\n", path, k->section, k->key, what);
	if (report_len >= sizeof report)
		report_len = sizeof report - 1;
}

static void test_both_files_document_every_key(void **state)
{
	(void)state;
	static struct offline_config c;
	struct cfg_schema s[OFFLINE_NSCHEMAS];
	const size_t ns = offline_schemas(&c, s);
	assert_int_equal(ns, OFFLINE_NSCHEMAS);
	static struct ini_text files[2];
	const char *rig = getenv("RTRIG_RIG_INI"), *sim = getenv("RTRIG_SIM_INI");
	read_lines(&files[0], rig ? rig : "config/rig.ini");
	read_lines(&files[1], sim ? sim : "config/sim.ini");
	report_len = 0;
	report[0] = '\0';
	size_t nkeys = 0, nmissing = 0;
	static char comment[64 * 1024];
	for (size_t i = 0; i < ns; i++) {
		for (size_t j = 0; j < s[i].nkeys; j++) {
			if (cfg_declared_before(s, i, j))
				continue;
			const struct cfg_key *k = &s[i].keys[j];
			nkeys++;
			for (int f = 0; f < 2; f++) {
				const struct ini_text *t = &files[f];
				const int at = key_line(t, k->section, k->key);
				if (at < 0) {
					note(t->path, k, "not set in its section");
					nmissing++;
					continue;
				}
				comment_above(t, at, comment, sizeof comment);
				char want[600];
				if (!has_unit(comment, k)) {
					snprintf(want, sizeof want, "unit \"%s\" not stated", k->unit);
					note(t->path, k, want);
					nmissing++;
				}
				if (!has_default(comment, k)) {
					snprintf(want, sizeof want, "\"default %s\" not stated",
						 k->def ? k->def : "(required)");
					note(t->path, k, want);
					nmissing++;
				}
				if (!has_range(comment, k)) {
					char r[128];
					range_text(k, r, sizeof r);
					snprintf(want, sizeof want, "%s not stated", r);
					note(t->path, k, want);
					nmissing++;
				}
			}
		}
	}
	free_lines(&files[0]);
	free_lines(&files[1]);
	if (nmissing) {
		print_error("%zu item(s) missing of %zu keys in 2 files:\n", nmissing, nkeys);
		tu_print_text(stderr, report);
	}
	assert_int_equal(nmissing, 0);
	assert_true(nkeys >= 200); /* the whole list, not a part of it */
}

/* The premise of the rule above: offline_schemas() is every module's table,
 * each once: the plant's six, the controller's, rtloop's two, the four
 * drivers' and the emulator's. */
static void test_schema_list_is_every_table(void **state)
{
	(void)state;
	static struct offline_config c;
	struct cfg_schema all[OFFLINE_NSCHEMAS], own[OFFLINE_NSCHEMAS + 4];
	const size_t na = offline_schemas(&c, all);
	size_t n = plant_params_schemas(&c.plant, own);
	own[n++] = ctl_params_schema(&c.ctl);
	own[n++] = rtl_rtloop_schema(&c.rtl.rt);
	own[n++] = rtl_bus_schema(&c.rtl.bus);
	own[n++] = xbeed_schema(&c.xbeed);
	own[n++] = stepperd_schema(&c.stepperd);
	own[n++] = servod_schema(&c.servod);
	own[n++] = loadcelld_schema(&c.loadcelld);
	own[n++] = emu_schema(&c.emu);
	assert_int_equal(n, na);
	for (size_t i = 0; i < n; i++) {
		int found = 0;
		for (size_t j = 0; j < na; j++)
			found += all[j].keys == own[i].keys && all[j].nkeys == own[i].nkeys;
		if (found != 1)
			print_error("the table of [%s] is %d times in offline_schemas()\n",
				    own[i].nkeys ? own[i].keys[0].section : "?", found);
		assert_int_equal(found, 1);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_both_files_document_every_key),
		cmocka_unit_test(test_schema_list_is_every_table),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
