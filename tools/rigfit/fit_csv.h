/*
 * fit_csv.h - rigfit's CSV reader: a table of numbers read by column name.
 *
 * File format: any number of leading lines that start with '#' (comments,
 * kept as the table's preamble; also blank lines), one header line of comma-separated column names, then
 * one row per line with as many fields as the header. CRLF line ends are
 * accepted. Only the requested columns are parsed (others may hold text,
 * like rigsim's phase and mode columns); each requested field must be a
 * finite decimal number (empty fields only where the request allows them:
 * they read as NaN, rigsim's "signal not in use"). Lines starting with '#'
 * after the header are notes (rtctl record's) and skipped; a row whose
 * sparse_key field is empty belongs to another record (rtctl record writes
 * one channel's fields per row) and is skipped, counted in skipped.
 *
 * Invariants
 *  - All or nothing: on any refusal the table is left empty and err says
 *    "FILE:LINE: column NAME: problem" (or "FILE: problem" without a line),
 *    naming the logical quantity too when it differs from the column. The
 *    one exception: a required column absent from the header
 *    (FIT_CSV_NO_COLUMN) leaves the header's names in the table (missing
 *    says which request), so the caller can point at what is there; a
 *    table read whole has them too. fit_csv_free() frees either.
 *  - Values are multiplied by the request's scale as they are read, so the
 *    table holds SI units whatever the file used.
 *  - line[i] is the file's line number of row i, for later messages.
 */
#ifndef RTRIG_RIGFIT_FIT_CSV_H
#define RTRIG_RIGFIT_FIT_CSV_H

#include <stdbool.h>
#include <stddef.h>

#define FIT_ERR_MAX 1024
#define FIT_CSV_MAX_COLS 32

struct fit_csv_req {
	const char *logical; /* name in messages, e.g. "omega2_rpm" */
	const char *column;  /* header name to look for */
	double scale;        /* multiplies every value (to SI) */
	bool required;       /* absent column: refusal (else col[] stays NULL) */
	bool allow_empty;    /* empty field: NaN (else a refusal) */
	bool sparse_key;     /* empty field: the row is another record's and is
			      * skipped whole (rtctl's recordings: one channel's
			      * fields per row) */
};

/* fit_csv_read()'s refusal of a file without a required column. */
#define FIT_CSV_NO_COLUMN (-2)

struct fit_csv {
	size_t nrows;
	size_t skipped;          /* rows of other records (sparse_key empty) */
	size_t ncols;            /* requests */
	double *col[FIT_CSV_MAX_COLS]; /* [nrows] per request, NULL when absent */
	int *line;               /* [nrows] source line of each row */
	int header_line;
	char **names;            /* [nnames] the header's column names */
	size_t nnames;
	char *names_buf;         /* what they point into */
	size_t missing;          /* FIT_CSV_NO_COLUMN: the request not found */
	char *preamble;          /* the '#' lines before the header, each ending
				  * in '\n' (NULL when there are none) */
};

/* Reads path. 0; FIT_CSV_NO_COLUMN with err (no rows, the names kept); or
 * -1 with err (the table is then empty). A header with no rows is not an
 * error here (nrows = 0): callers decide. */
int fit_csv_read(const char *path, const struct fit_csv_req *req, size_t nreq,
		 struct fit_csv *t, char err[FIT_ERR_MAX]);
void fit_csv_free(struct fit_csv *t);

/* A "# KEY = VALUE" line among the comments before the header (the writer's
 * stamp, e.g. "# plant.coupling = spring" in rigsim's plateau table): 1
 * with VALUE (blanks trimmed, truncated to n - 1 bytes) in out, 0 when no
 * such line. n must be at least 1. */
int fit_csv_preamble_value(const struct fit_csv *t, const char *key, char *out, size_t n);

/* The channel of a column named as rtctl record names them ("ctl." of
 * "ctl.omega2_rad_s"): its length with the '.', 0 when there is none. */
size_t fit_csv_channel_len(const char *column);

#endif
