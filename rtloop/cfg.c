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

#include "rtloop/cfg.h"

#define LINE_MAX_BYTES 1024 /* longer lines are refused, not truncated */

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

/* Applies one key=value from the file (line > 0) or an override (line < 0). */
static int apply(struct loader *L, const char *section, const char *key, const char *value,
		 int line)
{
	char at[CFG_ERR_MAX / 2];
	where(L, line, at, sizeof at);
	if (!*section) {
		failf(L, "%s%s: key outside any section: put it under its [section]", at, key);
		return 0;
	}
	if (!section_known(L, section)) {
		char known[CFG_ERR_MAX / 2] = "";
		size_t len = 0;
		for (size_t i = 0; i < L->ne && len + 24 < sizeof known; i++) {
			size_t j = 0;
			while (j < i && strcmp(L->e[j].k->section, L->e[i].k->section))
				j++;
			if (j == i) /* first key of its section */
				len += (size_t)snprintf(known + len, sizeof known - len, " %s",
							L->e[i].k->section);
		}
		failf(L, "%s[%s]: unknown section (known:%s)", at, section, known);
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
		failf(L, "%s%s.%s: unknown key in [%s] (misspelt? `--dump-config` lists every key)",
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
	L->nkeys_seen++;
	return apply(L, section, name, value, L->line);
}

/* inih's line reader: counts lines, refuses binary and over-long lines. */
static char *reader(char *str, int num, void *stream)
{
	struct loader *L = stream;
	char buf[LINE_MAX_BYTES + 2];
	size_t n = 0;
	int c;
	while ((c = getc(L->f)) != EOF) {
		if (n < sizeof buf - 1)
			buf[n] = (char)c;
		n++;
		if (c == '\n')
			break;
	}
	if (n == 0)
		return NULL;
	L->line++;
	if (L->failed)
		goto blank;
	size_t len = n < sizeof buf - 1 ? n : sizeof buf - 1;
	size_t limit = (size_t)num - 1 < LINE_MAX_BYTES ? (size_t)num - 1 : LINE_MAX_BYTES;
	if (n > limit) {
		failf(L, "%s:%d: line is %zu bytes, longer than the %zu allowed", L->path, L->line, n,
		      limit);
		goto blank;
	}
	for (size_t i = 0; i < len; i++) {
		unsigned char u = (unsigned char)buf[i];
		if ((u < 0x20 && u != '\t' && u != '\r' && u != '\n') || u == 0x7f) {
			failf(L, "%s:%d: binary data (byte 0x%02x at column %zu): not a text INI file",
			      L->path, L->line, u, i + 1);
			goto blank;
		}
	}
	memcpy(str, buf, len);
	str[len] = '\0';
	return str;
blank:
	/* keep inih reading to the end, without further handler calls */
	str[0] = '\n';
	str[1] = '\0';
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

int cfg_load(const char *path, const struct cfg_schema *schemas, size_t nschemas,
	     const char *const *overrides, size_t nover, char err[CFG_ERR_MAX])
{
	struct loader L = { .path = path, .err = err, .schemas = schemas, .nschemas = nschemas };
	err[0] = '\0';
	if (build_entries(&L, schemas, nschemas) < 0)
		return -1;
	apply_defaults(&L);
	if (path && !L.failed) {
		L.f = fopen(path, "r");
		if (!L.f) {
			failf(&L, "%s: cannot open: %s", path, strerror(errno));
		} else {
			/* Our keys are one line each: a continuation line is an error. */
			ini_allow_multiline = false;
			int rc = ini_parse_stream(reader, &L, handler, &L);
			if (ferror(L.f))
				failf(&L, "%s: read error: %s", path, strerror(errno));
			fclose(L.f);
			if (rc > 0 && (!L.failed || rc < L.err_line)) {
				L.failed = false; /* an earlier syntax error explains the rest */
				failf(&L, "%s:%d: syntax error: expected [section], key = value, or a "
					  "comment (; or #)",
				      path, rc);
			} else if (rc < 0) {
				failf(&L, "%s: cannot parse (inih error %d)", path, rc);
			}
			if (!L.failed && L.nkeys_seen == 0)
				failf(&L, "%s: no keys at all: empty or wrong file (see config/sim.ini)",
				      path);
		}
	}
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

void cfg_write(FILE *out, const struct cfg_schema *schemas, size_t nschemas)
{
	const char *last = NULL;
	for (size_t i = 0; i < nschemas; i++) {
		for (size_t j = 0; j < schemas[i].nkeys; j++) {
			const struct cfg_key *k = &schemas[i].keys[j];
			if (declared_before(schemas, i, j))
				continue; /* shared key: written once */
			if (!last || strcmp(last, k->section))
				fprintf(out, "%s[%s]\n", last ? "\n" : "", k->section);
			last = k->section;
			fprintf(out, "; %s", k->doc);
			if (k->unit && *k->unit)
				fprintf(out, " (%s)", k->unit);
			if (k->type == CFG_DOUBLE || k->type == CFG_INT)
				fprintf(out, "; range %.10g..%.10g", k->min, k->max);
			if (k->type == CFG_ENUM) {
				fputs("; one of", out);
				for (int c = 0; k->choices[c]; c++)
					fprintf(out, "%s %s", c ? "," : "", k->choices[c]);
			}
			fprintf(out, "; default %s\n%s = ", k->def ? k->def : "(required)", k->key);
			write_value(out, k, schemas[i].target);
			fputc('\n', out);
		}
	}
}
