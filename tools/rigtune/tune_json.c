/*
 * tune_json.c - streaming JSON writer (tune_json.h).
 *
 * Invariants
 *  - Two-space indentation, one member per line; numbers with 10
 *    significant digits ("%.10g"), which round-trips every value rigtune
 *    reports to far better than its accuracy.
 */
#include <math.h>

#include "tools/rigtune/tune_json.h"

static void put_string(FILE *f, const char *s)
{
	fputc('"', f);
	for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
		switch (*p) {
		case '"':
			fputs("\\\"", f);
			break;
		case '\\':
			fputs("\\\\", f);
			break;
		case '\n':
			fputs("\\n", f);
			break;
		case '\t':
			fputs("\\t", f);
			break;
		default:
			if (*p < 0x20)
				fprintf(f, "\\u%04x", *p);
			else
				fputc(*p, f);
		}
	}
	fputc('"', f);
}

/* Separator, indentation and key of the next member. */
static void member(struct tune_json *j, const char *key)
{
	if (j->has_items[j->depth])
		fputc(',', j->f);
	j->has_items[j->depth] = true;
	fputc('\n', j->f);
	for (int i = 0; i < j->depth; i++)
		fputs("  ", j->f);
	if (key) {
		put_string(j->f, key);
		fputs(": ", j->f);
	}
}

static void open_scope(struct tune_json *j, const char *key, char c)
{
	member(j, key);
	fputc(c, j->f);
	if (j->depth + 1 < TUNE_JSON_DEPTH)
		j->depth++;
	j->has_items[j->depth] = false;
	j->closer[j->depth] = c == '{' ? '}' : ']';
}

static void close_scope(struct tune_json *j)
{
	if (j->depth == 0)
		return; /* nothing open */
	const char c = j->closer[j->depth];
	const bool items = j->has_items[j->depth];
	j->depth--;
	if (items) {
		fputc('\n', j->f);
		for (int i = 0; i < j->depth; i++)
			fputs("  ", j->f);
	}
	fputc(c, j->f);
}

void tune_json_begin(struct tune_json *j, FILE *f)
{
	j->f = f;
	j->depth = 0;
	j->has_items[0] = false;
	fputc('{', f);
	j->depth = 1;
	j->has_items[1] = false;
	j->closer[1] = '}';
}

void tune_json_end(struct tune_json *j)
{
	while (j->depth > 0)
		close_scope(j);
	fputc('\n', j->f);
}

void tune_json_obj(struct tune_json *j, const char *key)
{
	open_scope(j, key, '{');
}

void tune_json_obj_end(struct tune_json *j)
{
	close_scope(j);
}

void tune_json_arr(struct tune_json *j, const char *key)
{
	open_scope(j, key, '[');
}

void tune_json_arr_end(struct tune_json *j)
{
	close_scope(j);
}

void tune_json_num(struct tune_json *j, const char *key, double v)
{
	member(j, key);
	if (isfinite(v))
		fprintf(j->f, "%.10g", v == 0.0 ? 0.0 : v);
	else
		fputs("null", j->f);
}

void tune_json_int(struct tune_json *j, const char *key, long v)
{
	member(j, key);
	fprintf(j->f, "%ld", v);
}

void tune_json_bool(struct tune_json *j, const char *key, bool v)
{
	member(j, key);
	fputs(v ? "true" : "false", j->f);
}

void tune_json_str(struct tune_json *j, const char *key, const char *s)
{
	member(j, key);
	put_string(j->f, s ? s : "");
}

void tune_json_null(struct tune_json *j, const char *key)
{
	member(j, key);
	fputs("null", j->f);
}
