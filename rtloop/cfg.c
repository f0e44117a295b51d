/*
 * cfg.c - schema-checked INI loading on top of inih (see cfg.h).
 *
 * inih does the INI syntax; this file feeds it line by line through a reader
 * that counts lines (so every message has file:line), refuses binary bytes
 * and over-long lines, and checks every key against the schemas: known
 * section and key, set once, right type, in range. Defaults are applied
 * first, overrides last; required keys are checked at the end.
 *
 * Invariant: the first problem found is the one reported (later ones are
 * often consequences); nothing is half-applied silently, the caller must
 * refuse to start on -1.
 */
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "rtloop/cfg.h"

#define LINE_MAX_BYTES 1024 /* longer lines are refused, not truncated */
#define SECTION_MAX 64      /* longest section name tracked (longer ones are unknown) */
#define SECTIONS_MAX 64     /* section headers tracked for duplicates */
#define SUBJECT_MAX 80      /* "section.key" or "[section]" named in a line's error */

struct entry {
	const struct cfg_key *k;
	void *target;
	int set_line; /* 0 = not set by file or override; -1 = by override */
};

struct loader {
	const char *path;
	FILE *f;
	int line;
	int err_line; /* line being read when the first error was found */
	int nkeys_seen;
	bool failed;
	char *err;
	struct entry *e;
	size_t ne;
	const struct cfg_schema *schemas;
	size_t nschemas;
	char section[SECTION_MAX]; /* the reader's current [section] */
	struct { char name[SECTION_MAX]; int line; } seen[SECTIONS_MAX];
	size_t nseen;
	const char *find_section, *find_key; /* cfg_line_of(): the key looked for */
	int found_line;
};

static void failf(struct loader *L, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void failf(struct loader *L, const char *fmt, ...)
{
	if (L->failed)
		return;
	L->failed = true;
	L->err_line = L->line;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(L->err, CFG_ERR_MAX, fmt, ap);
	va_end(ap);
}

/* "file:line: " (line > 0) or "--set " (line < 0) to begin messages. */
static void where(const struct loader *L, int line, char *buf, size_t n)
{
	if (line > 0)
		snprintf(buf, n, "%s:%d: ", L->path ? L->path : "(config)", line);
	else
		snprintf(buf, n, "--set ");
}

static const char *type_name(const struct cfg_key *k)
{
	switch (k->type) {
	case CFG_DOUBLE:
		return "a number";
	case CFG_INT:
		return "an integer";
	case CFG_BOOL:
		return "true or false";
	case CFG_STRING:
		return "a string";
	case CFG_ENUM:
		return "one of";
	}
	return "?";
}

/* Parses text into the key's field. Returns 0, or -1 with the reason. */
static int parse_value(const struct cfg_key *k, void *target, const char *v, char *why, size_t n)
{
	char *field = (char *)target + k->offset;
	char *end;
	switch (k->type) {
	case CFG_DOUBLE: {
		errno = 0;
		double d = strtod(v, &end);
		if (!*v || *end || errno == ERANGE || !isfinite(d))
			goto bad_number;
		if (d < k->min || d > k->max)
			goto bad_number;
		memcpy(field, &d, sizeof d);
		return 0;
	}
	case CFG_INT: {
		errno = 0;
		long l = strtol(v, &end, 0);
		if (!*v || *end || errno == ERANGE || (double)l < k->min || (double)l > k->max)
			goto bad_number;
		int i = (int)l;
		memcpy(field, &i, sizeof i);
		return 0;
	}
	case CFG_BOOL: {
		static const char *const yes[] = { "true", "yes", "on", "1" };
		static const char *const no[] = { "false", "no", "off", "0" };
		for (size_t i = 0; i < 4; i++) {
			bool b;
			if (!strcasecmp(v, yes[i]) || !strcasecmp(v, no[i])) {
				b = !strcasecmp(v, yes[i]);
				memcpy(field, &b, sizeof b);
				return 0;
			}
		}
		snprintf(why, n, "expected true or false (yes/no, on/off, 1/0), got \"%s\"", v);
		return -1;
	}
	case CFG_STRING: {
		size_t len = strlen(v);
		if (len >= k->str_size || (len == 0 && k->min > 0)) {
			snprintf(why, n, "expected a %sstring of at most %zu bytes, got %zu bytes",
				 k->min > 0 ? "non-empty " : "", k->str_size - 1, len);
			return -1;
		}
		memcpy(field, v, len + 1);
		return 0;
	}
	case CFG_ENUM: {
		for (int i = 0; k->choices[i]; i++)
			if (!strcmp(v, k->choices[i])) {
				memcpy(field, &i, sizeof i);
				return 0;
			}
		int off = snprintf(why, n, "expected one of");
		for (int i = 0; k->choices[i] && off > 0 && (size_t)off < n; i++)
			off += snprintf(why + off, n - (size_t)off, "%s %s", i ? "," : "",
					k->choices[i]);
		if (off > 0 && (size_t)off < n)
			snprintf(why + off, n - (size_t)off, ", got \"%s\"", v);
		return -1;
	}
	}
	snprintf(why, n, "schema error: unknown type");
	return -1;
bad_number:
	snprintf(why, n, "expected %s in %.10g..%.10g%s%s%s, got \"%s\"", type_name(k), k->min,
		 k->max, k->unit && *k->unit ? " (" : "", k->unit ? k->unit : "",
		 k->unit && *k->unit ? ")" : "", v);
	return -1;
}

static bool section_known(const struct loader *L, const char *section)
{
	for (size_t i = 0; i < L->ne; i++)
		if (!strcmp(L->e[i].k->section, section))
			return true;
	return false;
}

/* " rig rock ...": every section the schemas know, once each. */
static void known_sections(const struct loader *L, char *known, size_t n)
{
	size_t len = 0;
	known[0] = '\0';
	for (size_t i = 0; i < L->ne && len + 24 < n; i++) {
		size_t j = 0;
		while (j < i && strcmp(L->e[j].k->section, L->e[i].k->section))
			j++;
		if (j == i) /* first key of its section */
			len += (size_t)snprintf(known + len, n - len, " %s", L->e[i].k->section);
	}
}

/* The section (other than `not`) that declares key, or NULL. */
static const char *section_of_key(const struct loader *L, const char *key, const char *not)
{
	for (size_t i = 0; i < L->ne; i++)
		if (!strcmp(L->e[i].k->key, key) && strcmp(L->e[i].k->section, not))
			return L->e[i].k->section;
	return NULL;
}

/* Applies one key=value from the file (line > 0) or an override (line < 0). */
static int apply(struct loader *L, const char *section, const char *key, const char *value,
		 int line)
{
	char at[CFG_ERR_MAX / 2];
	where(L, line, at, sizeof at);
	if (!*section) {
		const char *home = section_of_key(L, key, "");
		if (home)
			failf(L, "%s%s: key outside any section: it is a key of [%s]: is the [%s] "
				 "header missing above it?",
			      at, key, home, home);
		else
			failf(L, "%s%s: key outside any section: put it under its [section]", at,
			      key);
		return 0;
	}
	if (!section_known(L, section)) {
		char known[CFG_ERR_MAX / 2];
		known_sections(L, known, sizeof known);
		failf(L, "%s[%s]: unknown section (known:%s)", at, section, known);
		return 0;
	}
	if (!*key) {
		failf(L, "%s[%s]: a value without a key (\"= %.40s\"): write key = value", at,
		      section, value);
		return 0;
	}
	bool matched = false;
	for (size_t i = 0; i < L->ne; i++) {
		struct entry *e = &L->e[i];
		if (strcmp(e->k->section, section) || strcmp(e->k->key, key))
			continue;
		if (line > 0 && e->set_line > 0) {
			failf(L, "%s%s.%s: duplicate key (first set at line %d): keep one", at, section,
			      key, e->set_line);
			return 0;
		}
		char why[CFG_ERR_MAX / 2];
		if (parse_value(e->k, e->target, value, why, sizeof why) < 0) {
			failf(L, "%s%s.%s: %s", at, section, key, why);
			return 0;
		}
		e->set_line = line;
		matched = true;
	}
	if (!matched) {
		const char *home = section_of_key(L, key, section);
		if (home && line > 0)
			failf(L, "%s%s.%s: unknown key in [%s]: it is a key of [%s]: is the [%s] "
				 "header missing above it?",
			      at, section, key, section, home, home);
		else
			failf(L, "%s%s.%s: unknown key in [%s] (misspelt? `--dump-config` lists "
				 "every key)",
			      at, section, key, section);
		return 0;
	}
	return 1;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
	struct loader *L = user;
	if (L->failed)
		return 1; /* first error wins; let inih finish quietly */
	if (L->find_key) { /* cfg_line_of() */
		if (!L->found_line && !strcmp(section, L->find_section) &&
		    !strcmp(name, L->find_key))
			L->found_line = L->line;
		return 1;
	}
	L->nkeys_seen++;
	return apply(L, section, name, value, L->line);
}

/* The subject a line's error names: "section.key" for a key line (its key
 * as far as '=', ':' or a blank), "[section]" for a header, "" otherwise;
 * printable bytes only. */
static void line_subject(const struct loader *L, const char *s, size_t len, char *out, size_t n)
{
	size_t i = 0, o = 0;
	out[0] = '\0';
	while (i < len && (s[i] == ' ' || s[i] == '\t'))
		i++;
	if (i == len || s[i] == ';' || s[i] == '#' || s[i] == '\r' || s[i] == '\n')
		return;
	bool header = s[i] == '[';
	if (!header && L->section[0])
		o = (size_t)snprintf(out, n, "%s.", L->section);
	for (; i < len && o + 1 < n; i++) {
		unsigned char u = (unsigned char)s[i];
		if (u < 0x20 || u >= 0x7f || (!header && (u == '=' || u == ':' || u == ' ')))
			break;
		out[o++] = (char)u;
		if (header && u == ']')
			break;
	}
	while (o > 0 && (out[o - 1] == ' ' || out[o - 1] == '\t'))
		o--;
	out[o] = '\0';
	if (!header && L->section[0] && o > 0 && out[o - 1] == '.')
		out[0] = '\0'; /* no key text */
}

/* "file:line: subject: " or "file:line: " to begin a line's message. */
static void line_where(const struct loader *L, const char *s, size_t len, char *buf, size_t n)
{
	char subj[SUBJECT_MAX];
	line_subject(L, s, len, subj, sizeof subj);
	snprintf(buf, n, "%s:%d: %s%s", L->path, L->line, subj, *subj ? ": " : "");
}

/* The checks inih does not make, on one whole line (no '\0' in it): a
 * section header must close and stand alone on its line, name a known
 * section, and appear once; any other line that is not blank or a comment
 * must be key = value (or key: value). Tracks the current section. */
static void check_syntax(struct loader *L, const char *s, size_t len)
{
	char at[CFG_ERR_MAX / 2];
	size_t i = 0;
	while (i < len && (s[i] == ' ' || s[i] == '\t'))
		i++;
	size_t e = len;
	while (e > i && (s[e - 1] == '\n' || s[e - 1] == '\r' || s[e - 1] == ' ' || s[e - 1] == '\t'))
		e--;
	if (i == e || s[i] == ';' || s[i] == '#')
		return;
	line_where(L, s, len, at, sizeof at);
	if (s[i] != '[') {
		if (!memchr(s + i, '=', e - i) && !memchr(s + i, ':', e - i))
			failf(L, "%ssyntax error: no '=' in \"%.*s\": write key = value", at,
			      (int)(e - i > 60 ? 60 : e - i), s + i);
		return;
	}
	const char *close = memchr(s + i, ']', e - i);
	if (!close) {
		failf(L, "%ssyntax error: the section header has no closing ']': write [%.*s]", at,
		      (int)(e - i - 1 > 60 ? 60 : e - i - 1), s + i + 1);
		return;
	}
	const char *after = close + 1;
	while (after < s + e && (*after == ' ' || *after == '\t'))
		after++;
	if (after < s + e && *after != ';' && *after != '#') {
		failf(L, "%ssyntax error: text after the section header: put keys on lines of their "
			 "own",
		      at);
		return;
	}
	size_t nl = (size_t)(close - (s + i + 1));
	if (nl >= SECTION_MAX) {
		failf(L, "%sunknown section (a name of %zu bytes)", at, nl);
		return;
	}
	memcpy(L->section, s + i + 1, nl);
	L->section[nl] = '\0';
	if (L->find_key)
		return; /* cfg_line_of(): the file was checked already */
	if (!section_known(L, L->section)) {
		char known[CFG_ERR_MAX / 2];
		known_sections(L, known, sizeof known);
		failf(L, "%sunknown section (known:%s)", at, known);
		return;
	}
	for (size_t k = 0; k < L->nseen; k++)
		if (!strcmp(L->seen[k].name, L->section)) {
			failf(L, "%sduplicate section (first at line %d): merge the two into one", at,
			      L->seen[k].line);
			return;
		}
	if (L->nseen < SECTIONS_MAX) {
		snprintf(L->seen[L->nseen].name, sizeof L->seen[L->nseen].name, "%s", L->section);
		L->seen[L->nseen++].line = L->line;
	}
}

/* inih's line reader: counts lines, refuses binary, over-long and
 * malformed lines. After the first error it ends the stream: the first
 * error is the one reported, and a line without end (/dev/zero) is never
 * read to its end. */
static char *reader(char *str, int num, void *stream)
{
	struct loader *L = stream;
	if (L->failed)
		return NULL;
	char buf[LINE_MAX_BYTES + 2];
	size_t limit = (size_t)num - 1 < LINE_MAX_BYTES ? (size_t)num - 1 : LINE_MAX_BYTES;
	size_t n = 0;
	int c;
	while ((c = getc(L->f)) != EOF) {
		if (n < limit)
			buf[n] = (char)c;
		n++;
		if (c == '\n' || n > limit)
			break;
	}
	if (n == 0)
		return NULL;
	L->line++;
	size_t len = n < limit ? n : limit;
	char at[CFG_ERR_MAX / 2];
	for (size_t i = 0; i < len; i++) {
		unsigned char u = (unsigned char)buf[i];
		if ((u < 0x20 && u != '\t' && u != '\r' && u != '\n') || u == 0x7f) {
			line_where(L, buf, i, at, sizeof at);
			failf(L, "%sbinary data (byte 0x%02x at column %zu): not a text INI file", at,
			      u, i + 1);
			return NULL;
		}
	}
	if (n > limit) {
		line_where(L, buf, len, at, sizeof at);
		failf(L, "%sline longer than the %zu bytes allowed: shorten it (a value this long is "
			 "not a setting)",
		      at, limit);
		return NULL;
	}
	check_syntax(L, buf, len);
	if (L->failed)
		return NULL;
	memcpy(str, buf, len);
	str[len] = '\0';
	return str;
}

static int build_entries(struct loader *L, const struct cfg_schema *s, size_t ns)
{
	size_t total = 0;
	for (size_t i = 0; i < ns; i++)
		total += s[i].nkeys;
	L->e = calloc(total ? total : 1, sizeof *L->e);
	if (!L->e) {
		failf(L, "out of memory");
		return -1;
	}
	for (size_t i = 0; i < ns; i++)
		for (size_t j = 0; j < s[i].nkeys; j++)
			L->e[L->ne++] = (struct entry){ .k = &s[i].keys[j], .target = s[i].target };
	/* A key declared by several modules (e.g. the [rig] mechanics, read by
	 * the plant and the controller) must mean the same thing in each. */
	for (size_t i = 0; i < L->ne; i++)
		for (size_t j = 0; j < i; j++) {
			const struct cfg_key *a = L->e[i].k, *b = L->e[j].k;
			if (strcmp(a->section, b->section) || strcmp(a->key, b->key))
				continue;
			if (a->type != b->type || a->min != b->min || a->max != b->max ||
			    (!a->def) != (!b->def) || (a->def && strcmp(a->def, b->def))) {
				failf(L, "schema conflict: %s.%s is declared twice with different "
					 "type, range or default (a bug in the program)",
				      a->section, a->key);
				free(L->e);
				L->e = NULL;
				return -1;
			}
		}
	return 0;
}

static void apply_defaults(struct loader *L)
{
	for (size_t i = 0; i < L->ne && !L->failed; i++) {
		const struct cfg_key *k = L->e[i].k;
		if (!k->def)
			continue;
		char why[CFG_ERR_MAX / 2];
		if (parse_value(k, L->e[i].target, k->def, why, sizeof why) < 0)
			failf(L, "schema default: %s.%s = \"%s\": %s (a bug in the program)",
			      k->section, k->key, k->def, why);
	}
}

static void apply_override(struct loader *L, const char *ov)
{
	const char *eq = strchr(ov, '=');
	const char *dot = strchr(ov, '.');
	if (!eq || !dot || dot > eq || dot == ov || eq == dot + 1) {
		failf(L, "--set \"%s\": expected section.key=value", ov);
		return;
	}
	char section[128], key[128];
	size_t sl = (size_t)(dot - ov), kl = (size_t)(eq - dot - 1);
	if (sl >= sizeof section || kl >= sizeof key) {
		failf(L, "--set \"%.40s...\": section or key too long", ov);
		return;
	}
	memcpy(section, ov, sl);
	section[sl] = '\0';
	memcpy(key, dot + 1, kl);
	key[kl] = '\0';
	apply(L, section, key, eq + 1, -1);
}

static void check_required(struct loader *L)
{
	for (size_t i = 0; i < L->ne && !L->failed; i++) {
		const struct cfg_key *k = L->e[i].k;
		if (!k->def && L->e[i].set_line == 0)
			failf(L, "%s: %s.%s: required key missing (%s%s%s): add it to [%s]",
			      L->path ? L->path : "(no file)", k->section, k->key, k->doc,
			      k->unit && *k->unit ? ", in " : "", k->unit ? k->unit : "",
			      k->section);
	}
}

/* Parses the file L->path into the entries (first error wins). */
static void load_file(struct loader *L)
{
	const char *path = L->path;
	L->f = fopen(path, "r");
	if (!L->f) {
		failf(L, "%s: cannot open: %s (the rig's configuration file given with -c, e.g. "
			 "config/sim.ini)",
		      path, strerror(errno));
		return;
	}
	struct stat st;
	if (fstat(fileno(L->f), &st) < 0) {
		failf(L, "%s: cannot stat: %s", path, strerror(errno));
	} else if (S_ISDIR(st.st_mode)) {
		failf(L, "%s: is a directory, not a configuration file: give the .ini file in it "
			 "(e.g. config/sim.ini)",
		      path);
	} else {
		/* Our keys are one line each: a continuation line is an error. */
		ini_allow_multiline = false;
		int rc = ini_parse_stream(reader, L, handler, L);
		if (ferror(L->f)) {
			int e = errno;
			L->failed = false; /* the read error explains what the parse saw */
			failf(L, "%s: read error after line %d: %s", path, L->line, strerror(e));
		} else if (rc > 0 && (!L->failed || rc < L->err_line)) {
			L->failed = false; /* an earlier syntax error explains the rest */
			failf(L, "%s:%d: syntax error: expected [section], key = value, or a comment "
				 "(; or #)",
			      path, rc);
		} else if (rc < 0) {
			failf(L, "%s: cannot parse (inih error %d)", path, rc);
		}
		if (!L->failed && L->line == 0)
			failf(L, "%s: empty file (0 bytes): not the rig's configuration (see "
				 "config/sim.ini)",
			      path);
		else if (!L->failed && L->nkeys_seen == 0)
			failf(L, "%s: no keys at all, only comments and blank lines: empty or wrong "
				 "file (see config/sim.ini)",
			      path);
	}
	if (fclose(L->f) != 0 && !L->failed)
		failf(L, "%s: close: %s", path, strerror(errno));
	L->f = NULL;
}

/* cfg_line_of(): the first line of a file already loaded that sets
 * section.key, 0 when none does (or the file cannot be read again). */
int cfg_line_of(const char *path, const char *section, const char *key)
{
	char err[CFG_ERR_MAX];
	struct loader L = { .path = path, .err = err, .find_section = section, .find_key = key };
	if (!path)
		return 0;
	L.f = fopen(path, "r");
	if (!L.f)
		return 0;
	ini_allow_multiline = false;
	(void)ini_parse_stream(reader, &L, handler, &L);
	int line = L.found_line;
	(void)fclose(L.f); /* read-only: nothing to lose */
	return line;
}

int cfg_load(const char *path, const struct cfg_schema *schemas, size_t nschemas,
	     const char *const *overrides, size_t nover, char err[CFG_ERR_MAX])
{
	struct loader L = { .path = path, .err = err, .schemas = schemas, .nschemas = nschemas };
	err[0] = '\0';
	if (build_entries(&L, schemas, nschemas) < 0)
		return -1;
	apply_defaults(&L);
	if (path && !L.failed)
		load_file(&L);
	for (size_t i = 0; i < nover && !L.failed; i++)
		apply_override(&L, overrides[i]);
	check_required(&L);
	free(L.e);
	return L.failed ? -1 : 0;
}

int cfg_apply(const struct cfg_schema *schemas, size_t nschemas, const char *const *overrides,
	      size_t nover, char err[CFG_ERR_MAX])
{
	struct loader L = { .err = err, .schemas = schemas, .nschemas = nschemas };
	err[0] = '\0';
	if (build_entries(&L, schemas, nschemas) < 0)
		return -1;
	for (size_t i = 0; i < nover && !L.failed; i++)
		apply_override(&L, overrides[i]);
	free(L.e);
	return L.failed ? -1 : 0;
}

int cfg_defaults(const struct cfg_schema *schemas, size_t nschemas, char err[CFG_ERR_MAX])
{
	struct loader L = { .err = err, .schemas = schemas, .nschemas = nschemas };
	err[0] = '\0';
	if (build_entries(&L, schemas, nschemas) < 0)
		return -1;
	apply_defaults(&L);
	free(L.e);
	return L.failed ? -1 : 0;
}

static void write_value(FILE *out, const struct cfg_key *k, const void *target)
{
	const char *field = (const char *)target + k->offset;
	switch (k->type) {
	case CFG_DOUBLE: {
		double d;
		memcpy(&d, field, sizeof d);
		fprintf(out, "%.10g", d);
		break;
	}
	case CFG_INT: {
		int i;
		memcpy(&i, field, sizeof i);
		fprintf(out, "%d", i);
		break;
	}
	case CFG_BOOL: {
		bool b;
		memcpy(&b, field, sizeof b);
		fputs(b ? "true" : "false", out);
		break;
	}
	case CFG_STRING:
		fputs(field, out);
		break;
	case CFG_ENUM: {
		int i;
		memcpy(&i, field, sizeof i);
		fputs(k->choices[i], out);
		break;
	}
	}
}

/* True when an earlier row of the schemas declares the same section.key. */
static bool declared_before(const struct cfg_schema *schemas, size_t si, size_t kj)
{
	const struct cfg_key *k = &schemas[si].keys[kj];
	for (size_t i = 0; i <= si; i++)
		for (size_t j = 0; j < (i == si ? kj : schemas[i].nkeys); j++)
			if (!strcmp(schemas[i].keys[j].section, k->section) &&
			    !strcmp(schemas[i].keys[j].key, k->key))
				return true;
	return false;
}

/* True when an earlier row of the schemas is in k's section. */
static bool section_before(const struct cfg_schema *schemas, size_t si, size_t kj)
{
	const struct cfg_key *k = &schemas[si].keys[kj];
	for (size_t i = 0; i <= si; i++)
		for (size_t j = 0; j < (i == si ? kj : schemas[i].nkeys); j++)
			if (!strcmp(schemas[i].keys[j].section, k->section))
				return true;
	return false;
}

/* Writes text as "; " comment lines of at most about 100 bytes (a line of
 * the file may not pass the reader's limit), broken at blanks. */
static void write_comment(FILE *out, const char *text)
{
	const size_t width = 96;
	while (*text) {
		size_t n = strlen(text);
		if (n > width) {
			n = width;
			while (n > width / 2 && text[n] != ' ')
				n--;
			if (text[n] != ' ')
				n = width; /* one long word: cut it */
		}
		fprintf(out, "; %.*s\n", (int)n, text);
		text += n;
		while (*text == ' ')
			text++;
	}
}

static void write_key(FILE *out, const struct cfg_key *k, const void *target)
{
	char c[2048];
	size_t len = (size_t)snprintf(c, sizeof c, "%s", k->doc);
	if (k->unit && *k->unit && len < sizeof c)
		len += (size_t)snprintf(c + len, sizeof c - len, " (%s)", k->unit);
	if ((k->type == CFG_DOUBLE || k->type == CFG_INT) && len < sizeof c)
		len += (size_t)snprintf(c + len, sizeof c - len, "; range %.10g..%.10g", k->min,
					k->max);
	if (k->type == CFG_ENUM && len < sizeof c) {
		len += (size_t)snprintf(c + len, sizeof c - len, "; one of");
		for (int i = 0; k->choices[i] && len < sizeof c; i++)
			len += (size_t)snprintf(c + len, sizeof c - len, "%s %s", i ? "," : "",
						k->choices[i]);
	}
	if (len < sizeof c)
		snprintf(c + len, sizeof c - len, "; default %s", k->def ? k->def : "(required)");
	write_comment(out, c);
	fprintf(out, "%s = ", k->key);
	write_value(out, k, target);
	fputc('\n', out);
}

/* Each section once (a file with a section twice is refused), in the order
 * of its first key; its keys in schema order, a shared key once. */
void cfg_write(FILE *out, const struct cfg_schema *schemas, size_t nschemas)
{
	bool first = true;
	for (size_t i = 0; i < nschemas; i++)
		for (size_t j = 0; j < schemas[i].nkeys; j++) {
			const char *sec = schemas[i].keys[j].section;
			if (section_before(schemas, i, j))
				continue; /* written with its section */
			fprintf(out, "%s[%s]\n", first ? "" : "\n", sec);
			first = false;
			for (size_t i2 = i; i2 < nschemas; i2++)
				for (size_t j2 = i2 == i ? j : 0; j2 < schemas[i2].nkeys; j2++) {
					const struct cfg_key *k = &schemas[i2].keys[j2];
					if (strcmp(k->section, sec) || declared_before(schemas, i2, j2))
						continue; /* another section, or a shared key */
					write_key(out, k, schemas[i2].target);
				}
		}
}

void cfg_explain(char err[CFG_ERR_MAX], const char *path, const char *const *ov, size_t nov,
		 const char *why)
{
	char text[CFG_ERR_MAX];
	snprintf(text, sizeof text, "%s", why); /* why may be err itself */
	/* "section.key must ..." becomes "section.key: must ...": the key first,
	 * then its problem, as in every other message */
	size_t lead = strspn(text, "abcdefghijklmnopqrstuvwxyz0123456789_.");
	if (lead > 2 && text[lead] == ' ' && memchr(text, '.', lead) && text[lead - 1] != '.') {
		char keyed[CFG_ERR_MAX];
		snprintf(keyed, sizeof keyed, "%.*s:%.*s", (int)lead, text, CFG_ERR_MAX - 80,
			 text + lead);
		memcpy(text, keyed, sizeof text);
	}
	const char *file = path ? path : "(defaults)";
	int line = 0;
	for (const char *p = text; *p && !line; p++) {
		if (!(*p >= 'a' && *p <= 'z') || (p > text && (p[-1] == '_' || p[-1] == '.' ||
							      (p[-1] >= 'a' && p[-1] <= 'z') ||
							      (p[-1] >= '0' && p[-1] <= '9'))))
			continue;
		size_t sl = strspn(p, "abcdefghijklmnopqrstuvwxyz0123456789_");
		if (p[sl] != '.' || !(p[sl + 1] >= 'a' && p[sl + 1] <= 'z'))
			continue;
		size_t kl = strspn(p + sl + 1, "abcdefghijklmnopqrstuvwxyz0123456789_");
		char section[SECTION_MAX], key[SECTION_MAX];
		if (sl >= sizeof section || kl >= sizeof key)
			continue;
		memcpy(section, p, sl);
		section[sl] = '\0';
		memcpy(key, p + sl + 1, kl);
		key[kl] = '\0';
		bool overridden = false;
		for (size_t i = 0; i < nov; i++)
			if (!strncmp(ov[i], p, sl + 1 + kl) && ov[i][sl + 1 + kl] == '=')
				overridden = true;
		if (overridden)
			break; /* the value came from --set: no line of the file to name */
		line = cfg_line_of(path, section, key);
		p += sl + kl;
	}
	if (line > 0)
		snprintf(err, CFG_ERR_MAX, "%.200s:%d: %.290s", file, line, text);
	else
		snprintf(err, CFG_ERR_MAX, "%.200s: %.300s", file, text);
}
