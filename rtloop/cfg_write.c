/*
 * cfg_write.c - cfg_write(): the schemas' keys as an INI file the loader
 * reads back (see cfg.h): every key with its documentation, unit, range and
 * default as "; " comments, then its current value.
 *
 * Invariants: each section is written once, in the order of its first key
 * (the loader refuses a section twice); a key shared by several schemas is
 * written once; no line passes the loader's line limit (comments wrapped at
 * about 100 bytes).
 */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "rtloop/cfg.h"
#include "rtloop/cfg_value.h"

bool cfg_declared_before(const struct cfg_schema *schemas, size_t si, size_t kj)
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
	cfg_value_write(out, k, target);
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
					if (strcmp(k->section, sec) || cfg_declared_before(schemas, i2, j2))
						continue; /* another section, or a shared key */
					write_key(out, k, schemas[i2].target);
				}
		}
}
