/*
 * fit_csv.c - see fit_csv.h. Invariants kept here: a row is appended to the
 * table only after every requested field of it parsed; the growth of the
 * column arrays is checked for overflow; every read error is reported.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/rigfit/fit_csv.h"

struct reader {
	const char *path;
	const struct fit_csv_req *req;
	size_t nreq;
	int field_of[FIT_CSV_MAX_COLS]; /* header field of each request, -1 absent */
	size_t nfields;                 /* header fields */
	size_t cap;
	struct fit_csv *t;
	char *err;
};

static void strip_eol(char *s, ssize_t *n)
{
	while (*n > 0 && (s[*n - 1] == '\n' || s[*n - 1] == '\r'))
		s[--*n] = '\0';
}

static char *trim(char *s)
{
	while (*s == ' ' || *s == '\t')
		s++;
	size_t n = strlen(s);
	while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t'))
		s[--n] = '\0';
	return s;
}

/* Splits s in place at commas into at most max fields; returns the count
 * (which may exceed max: the extra fields are counted, not stored). */
static size_t split(char *s, char **f, size_t max)
{
	size_t n = 0;
	for (char *p = s;;) {
		char *c = strchr(p, ',');
		if (c)
			*c = '\0';
		if (n < max)
			f[n] = trim(p);
		n++;
		if (!c)
			return n;
		p = c + 1;
	}
}

/* "column NAME" or "column NAME (LOGICAL)" when the two differ. */
static void colname(const struct fit_csv_req *r, char *out, size_t n)
{
	if (strcmp(r->logical, r->column))
		snprintf(out, n, "column %s (%s)", r->column, r->logical);
	else
		snprintf(out, n, "column %s", r->column);
}

/* Keeps the header's names (split in place in a copy of the line). */
static int keep_names(struct reader *R, const char *line)
{
	struct fit_csv *t = R->t;
	size_t n = 1;
	for (const char *c = line; (c = strchr(c, ',')); c++)
		n++;
	t->names_buf = strdup(line);
	t->names = malloc(n * sizeof *t->names);
	if (!t->names_buf || !t->names) {
		snprintf(R->err, FIT_ERR_MAX, "%s: out of memory for the header", R->path);
		return -1;
	}
	t->nnames = split(t->names_buf, t->names, n);
	return 0;
}

/* Appends a leading comment line to the table's preamble. */
static int keep_preamble(struct reader *R, const char *line)
{
	struct fit_csv *t = R->t;
	size_t have = t->preamble ? strlen(t->preamble) : 0, add = strlen(line);
	char *p = realloc(t->preamble, have + add + 2);
	if (!p) {
		snprintf(R->err, FIT_ERR_MAX, "%s: out of memory for the comments before the header",
			 R->path);
		return -1;
	}
	memcpy(p + have, line, add);
	p[have + add] = '\n';
	p[have + add + 1] = '\0';
	t->preamble = p;
	return 0;
}

int fit_csv_preamble_value(const struct fit_csv *t, const char *key, char *out, size_t n)
{
	size_t kl = strlen(key);
	for (const char *l = t->preamble; l && *l;) {
		const char *end = strchr(l, '\n'), *v = l + 1;
		while (*v == ' ' || *v == '\t')
			v++;
		if (!strncmp(v, key, kl)) {
			v += kl;
			while (*v == ' ' || *v == '\t')
				v++;
			if (*v == '=') {
				v++;
				while (*v == ' ' || *v == '\t')
					v++;
				size_t len = (size_t)(end - v);
				while (len > 0 && (v[len - 1] == ' ' || v[len - 1] == '\t'))
					len--;
				if (len >= n)
					len = n - 1; /* truncated, as said */
				snprintf(out, n, "%.*s", (int)len, v);
				return 1;
			}
		}
		l = end + 1;
	}
	return 0;
}

static int header(struct reader *R, char *line, int lineno)
{
	char *f[256];
	if (keep_names(R, line) < 0)
		return -1;
	size_t n = split(line, f, 256);
	if (n > 256) {
		snprintf(R->err, FIT_ERR_MAX, "%s:%d: header has %zu columns, at most 256 are read",
			 R->path, lineno, n);
		return -1;
	}
	R->nfields = n;
	for (size_t i = 0; i < R->nreq; i++) {
		R->field_of[i] = -1;
		for (size_t k = 0; k < n; k++) {
			if (strcmp(f[k], R->req[i].column))
				continue;
			if (R->field_of[i] >= 0) {
				snprintf(R->err, FIT_ERR_MAX,
					 "%s:%d: column %s appears twice in the header (fields %d and %zu)",
					 R->path, lineno, R->req[i].column, R->field_of[i] + 1, k + 1);
				return -1;
			}
			R->field_of[i] = (int)k;
		}
		if (R->field_of[i] < 0 && R->req[i].required) {
			char cn[160];
			colname(&R->req[i], cn, sizeof cn);
			snprintf(R->err, FIT_ERR_MAX, "%s:%d: %s: no such column in the header", R->path,
				 lineno, cn);
			R->t->missing = i;
			return FIT_CSV_NO_COLUMN;
		}
	}
	R->t->header_line = lineno;
	return 0;
}

static int grow(struct reader *R)
{
	struct fit_csv *t = R->t;
	if (t->nrows < R->cap)
		return 0;
	size_t cap = R->cap ? R->cap * 2 : 4096;
	if (cap > SIZE_MAX / sizeof(double)) {
		snprintf(R->err, FIT_ERR_MAX, "%s: too many rows", R->path);
		return -1;
	}
	for (size_t i = 0; i < R->nreq; i++) {
		if (R->field_of[i] < 0)
			continue;
		double *p = realloc(t->col[i], cap * sizeof(double));
		if (!p)
			goto oom;
		t->col[i] = p;
	}
	int *l = realloc(t->line, cap * sizeof(int));
	if (!l)
		goto oom;
	t->line = l;
	R->cap = cap;
	return 0;
oom:
	snprintf(R->err, FIT_ERR_MAX, "%s: out of memory after %zu rows", R->path, t->nrows);
	return -1;
}

size_t fit_csv_channel_len(const char *column)
{
	const char *dot = strrchr(column, '.');
	return dot ? (size_t)(dot - column) + 1 : 0;
}

/* An empty field of q in a row that the sparse key says is read: when the
 * two columns are of different channels, says so into out. */
static void other_channel(const struct reader *R, const struct fit_csv_req *q, char *out,
			  size_t n)
{
	for (size_t i = 0; i < R->nreq; i++) {
		const char *key = R->req[i].column;
		if (!R->req[i].sparse_key || R->field_of[i] < 0)
			continue;
		size_t kl = fit_csv_channel_len(key), ql = fit_csv_channel_len(q->column);
		if (!kl || !ql || (kl == ql && !strncmp(key, q->column, kl)))
			return;
		char same[256];
		snprintf(same, sizeof same, "%.*s%s", (int)kl, key, q->column + ql);
		bool there = false;
		for (size_t k = 0; k < R->t->nnames; k++)
			there |= !strcmp(R->t->names[k], same);
		if (there)
			snprintf(out, n, " (rows are read where %s is filled, and such a row holds only "
				 "channel %.*s's fields: read every quantity from that channel, here %s)",
				 key, (int)kl - 1, key, same);
		else
			snprintf(out, n, " (rows are read where %s is filled, and such a row holds only "
				 "channel %.*s's fields, which have no %s: read every quantity from one "
				 "channel that has them all, e.g. rtctl's ctl)", key, (int)kl - 1, key,
				 q->column + ql);
		return;
	}
}

static int row(struct reader *R, char *line, int lineno)
{
	char *f[256];
	size_t n = split(line, f, 256);
	if (n != R->nfields) {
		snprintf(R->err, FIT_ERR_MAX, "%s:%d: %zu fields, the header (line %d) has %zu", R->path,
			 lineno, n, R->t->header_line, R->nfields);
		return -1;
	}
	if (grow(R) < 0)
		return -1;
	struct fit_csv *t = R->t;
	for (size_t i = 0; i < R->nreq; i++)
		if (R->field_of[i] >= 0 && R->req[i].sparse_key && !*f[R->field_of[i]]) {
			t->skipped++;
			return 0; /* a row of another record (channel): not ours */
		}
	for (size_t i = 0; i < R->nreq; i++) {
		if (R->field_of[i] < 0)
			continue;
		const char *s = f[R->field_of[i]];
		const struct fit_csv_req *q = &R->req[i];
		double v;
		if (!*s && q->allow_empty) {
			v = NAN;
		} else {
			char *end;
			/* underflow (ERANGE with a subnormal or zero result) is
			 * accepted: rigsim writes decaying signals down to 5e-324 */
			v = strtod(s, &end);
			if (!*s || *end || !isfinite(v)) {
				char cn[160];
				colname(q, cn, sizeof cn);
				int w = snprintf(R->err, FIT_ERR_MAX,
						 "%s:%d: %s: expected a %snumber, got \"%.40s\"", R->path,
						 lineno, cn, *s && !*end ? "finite " : "", s);
				if (!*s && w > 0 && w < FIT_ERR_MAX)
					other_channel(R, q, R->err + w, FIT_ERR_MAX - (size_t)w);
				return -1;
			}
			v *= q->scale;
		}
		t->col[i][t->nrows] = v;
	}
	t->line[t->nrows++] = lineno;
	return 0;
}

int fit_csv_read(const char *path, const struct fit_csv_req *req, size_t nreq,
		 struct fit_csv *t, char err[FIT_ERR_MAX])
{
	memset(t, 0, sizeof *t);
	err[0] = '\0';
	if (nreq > FIT_CSV_MAX_COLS) {
		snprintf(err, FIT_ERR_MAX, "%s: %zu columns requested, at most %d", path, nreq,
			 FIT_CSV_MAX_COLS);
		return -1;
	}
	t->ncols = nreq;
	struct reader R = { .path = path, .req = req, .nreq = nreq, .t = t, .err = err };
	FILE *f = fopen(path, "r");
	if (!f) {
		snprintf(err, FIT_ERR_MAX, "%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	char *buf = NULL;
	size_t bufsz = 0;
	ssize_t n;
	int lineno = 0, have_header = 0, rc = 0, any = 0;
	while ((n = getline(&buf, &bufsz, f)) >= 0) {
		lineno++;
		any = 1;
		if ((size_t)n != strlen(buf)) {
			snprintf(err, FIT_ERR_MAX, "%s:%d: binary data (a NUL byte)", path, lineno);
			rc = -1;
			break;
		}
		strip_eol(buf, &n);
		if (!have_header) {
			char *s = trim(buf);
			if (*s == '#' && (rc = keep_preamble(&R, s)) < 0)
				break;
			if (!*s || *s == '#')
				continue;
			if ((rc = header(&R, s, lineno)) < 0)
				break;
			have_header = 1;
			continue;
		}
		if (n == 0 || buf[0] == '#') /* a blank line, or a note (rtctl record's) */
			continue;
		if ((rc = row(&R, buf, lineno)) < 0)
			break;
	}
	if (rc == 0 && ferror(f)) {
		snprintf(err, FIT_ERR_MAX, "%s: read error: %s", path, strerror(errno));
		rc = -1;
	}
	if (rc == 0 && !have_header) {
		snprintf(err, FIT_ERR_MAX, any ? "%s: no header line (only comments)"
					       : "%s: empty file (no header line)",
			 path);
		rc = -1;
	}
	free(buf);
	if (fclose(f) != 0 && rc == 0) {
		snprintf(err, FIT_ERR_MAX, "%s: close: %s", path, strerror(errno));
		rc = -1;
	}
	if (rc == FIT_CSV_NO_COLUMN) { /* the names stay, for the caller's hint */
		struct fit_csv keep = *t;
		t->names = NULL;
		t->names_buf = NULL;
		fit_csv_free(t);
		t->names = keep.names;
		t->names_buf = keep.names_buf;
		t->nnames = keep.nnames;
		t->missing = keep.missing;
	} else if (rc < 0) {
		fit_csv_free(t);
	}
	return rc;
}

void fit_csv_free(struct fit_csv *t)
{
	for (size_t i = 0; i < FIT_CSV_MAX_COLS; i++)
		free(t->col[i]);
	free(t->line);
	free(t->names);
	free(t->names_buf);
	free(t->preamble);
	memset(t, 0, sizeof *t);
}
