/*
 * fit_map.c - see fit_map.h. The table below is the one place that knows
 * the stems and units; a logical name is valid exactly when it is a stem
 * followed by "_" and one of its units (or the bare stem when the unit is
 * empty).
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "tools/rigfit/fit_map.h"

struct unit {
	const char *suffix;
	double to_si;
};

static const struct {
	const char *stem;
	const char *si;   /* stem and SI unit */
	const char *what; /* in messages */
	struct unit u[3]; /* the first is SI */
} qtys[FQ_COUNT] = {
	[FQ_T] = { "t", "t_s", "the time", { { "s", 1 }, { "ms", 1e-3 } } },
	[FQ_OMEGA1] = { "omega1", "omega1_rad_s", "the top-drive speed",
			{ { "rad_s", 1 }, { "rpm", FIT_RAD_S_PER_RPM } } },
	[FQ_OMEGA2] = { "omega2", "omega2_rad_s", "the bit speed",
			{ { "rad_s", 1 }, { "rpm", FIT_RAD_S_PER_RPM } } },
	[FQ_OMEGA2_STD] = { "omega2_std", "omega2_std_rad_s", "the bit speed's std",
			    { { "rad_s", 1 }, { "rpm", FIT_RAD_S_PER_RPM } } },
	[FQ_WOB] = { "wob", "wob_n", "the WOB", { { "n", 1 }, { "kn", 1e3 } } },
	[FQ_WOB_STD] = { "wob_std", "wob_std_n", "the WOB's std", { { "n", 1 }, { "kn", 1e3 } } },
	[FQ_TOB] = { "tob", "tob_nm", "the TOB", { { "nm", 1 }, { "knm", 1e3 } } },
	[FQ_TOB_STD] = { "tob_std", "tob_std_nm", "the TOB's std", { { "nm", 1 }, { "knm", 1e3 } } },
	[FQ_WINDUP] = { "windup", "windup_rad", "the windup",
			{ { "rad", 1 }, { "deg", 3.14159265358979323846 / 180 } } },
	[FQ_N_LOAD] = { "n_load", "n_load", "the load-cell sample count", { { "", 1 } } },
	[FQ_N_OMEGA2] = { "n_omega2", "n_omega2", "the bit-speed sample count", { { "", 1 } } },
	[FQ_COMPLETE] = { "complete", "complete", "the complete flag", { { "", 1 } } },
	[FQ_PLATEAU] = { "plateau", "plateau", "the plateau number", { { "", 1 } } },
};

const char *fit_qty_si_name(enum fit_qty q)
{
	return qtys[q].si;
}

void fit_map_init(struct fit_map *m)
{
	memset(m, 0, sizeof *m);
}

/* Finds the quantity and unit of a logical name; -1 when none matches. */
static int lookup(const char *name, size_t len, double *scale)
{
	for (int q = 0; q < FQ_COUNT; q++) {
		size_t sl = strlen(qtys[q].stem);
		if (len < sl || strncmp(name, qtys[q].stem, sl))
			continue;
		for (size_t k = 0; k < 3 && qtys[q].u[k].suffix; k++) {
			const char *u = qtys[q].u[k].suffix;
			size_t ul = strlen(u);
			bool ok = *u ? len == sl + 1 + ul && name[sl] == '_' && !strncmp(name + sl + 1, u, ul)
				     : len == sl;
			if (ok) {
				*scale = qtys[q].u[k].to_si;
				return q;
			}
		}
	}
	return -1;
}

static void list_names(char *out, size_t n)
{
	size_t used = 0;
	out[0] = '\0';
	for (int q = 0; q < FQ_COUNT; q++)
		for (size_t k = 0; k < 3 && qtys[q].u[k].suffix; k++) {
			const char *u = qtys[q].u[k].suffix;
			int w = snprintf(out + used, n - used, "%s%s%s%s", used ? ", " : "",
					 qtys[q].stem, *u ? "_" : "", u);
			if (w < 0 || (size_t)w >= n - used)
				return;
			used += (size_t)w;
		}
}

int fit_map_parse(struct fit_map *m, const char *arg, char err[FIT_ERR_MAX])
{
	const char *eq = strchr(arg, '=');
	if (!eq || eq == arg || !eq[1]) {
		snprintf(err, FIT_ERR_MAX, "--map %s: expected LOGICAL=COLUMN, e.g. omega2_rpm=bit_speed_rpm",
			 arg);
		return -1;
	}
	double scale = 1;
	int q = lookup(arg, (size_t)(eq - arg), &scale);
	if (q < 0) {
		char names[400];
		list_names(names, sizeof names);
		snprintf(err, FIT_ERR_MAX, "--map %s: unknown logical name \"%.*s\" (one of: %s)", arg,
			 (int)(eq - arg), arg, names);
		return -1;
	}
	if (m->column[q]) {
		snprintf(err, FIT_ERR_MAX, "--map %s: %s is already mapped (as %s=%s)", arg,
			 fit_qty_si_name((enum fit_qty)q), m->logical[q], m->column[q]);
		return -1;
	}
	m->column[q] = eq + 1;
	snprintf(m->logical[q], sizeof m->logical[q], "%.*s", (int)(eq - arg), arg);
	m->scale[q] = scale;
	return 0;
}

const char *fit_map_column(const struct fit_map *m, const struct fit_col *c)
{
	return m->column[c->q] ? m->column[c->q] : c->def_column;
}

/* ---- the hint for a column that is not there ---- */

/* The quantity a header name holds: its part after the last '.' (the
 * channel's prefix in an rtctl recording) is a logical name of it. */
static int qty_of(const char *name)
{
	const char *f = name + fit_csv_channel_len(name);
	double scale;
	return lookup(f, strlen(f), &scale);
}

/* The header name with prefix P (pl bytes) that holds q, or NULL. */
static const char *with_prefix(const struct fit_csv *t, const char *P, size_t pl, enum fit_qty q)
{
	for (size_t k = 0; k < t->nnames; k++)
		if (fit_csv_channel_len(t->names[k]) == pl && !strncmp(t->names[k], P, pl) &&
		    qty_of(t->names[k]) == (int)q)
			return t->names[k];
	return NULL;
}

static bool in_header(const struct fit_csv *t, const char *column)
{
	for (size_t k = 0; k < t->nnames; k++)
		if (!strcmp(t->names[k], column))
			return true;
	return false;
}

/* Where col's quantity would be read from when every quantity comes from
 * the channel P (pl bytes, with its '.'; 0: no channel): the user's column
 * when it is in P or in no channel, else the default column when it is
 * there and the user mapped none, else P's column of that quantity (*fix
 * true: a --map to give), else NULL. */
static const char *source(const struct fit_map *m, const struct fit_col *col,
			  const struct fit_csv *t, const char *P, size_t pl, bool *fix)
{
	const char *u = m->column[col->q];
	size_t ul = u ? fit_csv_channel_len(u) : 0;
	*fix = false;
	if (u && in_header(t, u) && (!ul || (ul == pl && !strncmp(u, P, pl))))
		return u;
	if (!u && in_header(t, col->def_column))
		return col->def_column;
	*fix = true;
	return with_prefix(t, P, pl, col->q);
}

/* How many of the verb's quantities the channel P answers; -1 when a
 * required one would have no column. */
static int coverage(const struct fit_map *m, const struct fit_col *cols, size_t ncols,
		    const struct fit_csv *t, const char *P, size_t pl)
{
	int score = 0;
	for (size_t i = 0; i < ncols; i++) {
		bool fix;
		bool ok = source(m, &cols[i], t, P, pl, &fix) != NULL;
		if (!ok && cols[i].required)
			return -1;
		score += ok;
	}
	return score;
}

#define HINT_LISTED 6

/* Appends to err (which holds used bytes) what the header offers for the
 * missing quantity: its columns, and the --map options that would read
 * the verb's quantities from one channel. */
static void hint(const struct fit_map *m, const struct fit_col *cols, size_t ncols,
		 const struct fit_csv *t, char *err, size_t used)
{
	enum fit_qty q = cols[t->missing].q;
	char *o = err + used;
	size_t n = FIT_ERR_MAX - used;
#define PUT(...)                                                                                 \
	do {                                                                                     \
		int w_ = snprintf(o, n, __VA_ARGS__);                                            \
		if (w_ < 0 || (size_t)w_ >= n)                                                   \
			return;                                                                  \
		o += w_;                                                                         \
		n -= (size_t)w_;                                                                 \
	} while (0)
	bool reads_t = false;
	for (size_t i = 0; i < ncols; i++)
		reads_t |= cols[i].q == FQ_T;
	for (size_t k = 0; !reads_t && k < t->nnames; k++)
		if (qty_of(t->names[k]) == FQ_T) {
			PUT("; a recording (it has %s)? read it with --recording", t->names[k]);
			return;
		}
	size_t found = 0, best = SIZE_MAX;
	int best_score = -1;
	for (size_t k = 0; k < t->nnames; k++) {
		if (qty_of(t->names[k]) != (int)q)
			continue;
		if (found < HINT_LISTED)
			PUT("%s%s", found ? ", " : "; columns of this quantity: ", t->names[k]);
		else if (found == HINT_LISTED)
			PUT(", ...");
		found++;
		int sc = coverage(m, cols, ncols, t, t->names[k], fit_csv_channel_len(t->names[k]));
		if (sc > best_score) {
			best_score = sc;
			best = k;
		}
	}
	if (!found) {
		PUT("; no column is named like %s (%s_UNIT, also after a CHANNEL. prefix): name %s's "
		    "column with --map %s=COLUMN", qtys[q].si, qtys[q].stem, qtys[q].what, qtys[q].si);
		return;
	}
	if (best_score < 0) {
		PUT("; no channel has all the quantities rigfit needs here: name each column with "
		    "--map");
		return;
	}
	const char *P = t->names[best];
	size_t pl = fit_csv_channel_len(P);
	PUT("; say which with --map, e.g.");
	for (size_t i = 0; i < ncols; i++) {
		bool fix;
		const char *c = source(m, &cols[i], t, P, pl, &fix);
		if (c && fix)
			PUT(" --map %s=%s", c + pl, c);
	}
	if (pl)
		PUT(" (every quantity from the one channel %.*s: an rtctl recording fills only the "
		    "row's own channel's fields)", (int)(pl - 1), P);
#undef PUT
}

int fit_map_read(const struct fit_map *m, const char *verb, const char *path,
		 const struct fit_col *cols, size_t ncols, struct fit_csv *out,
		 char err[FIT_ERR_MAX])
{
	for (int q = 0; q < FQ_COUNT; q++) {
		if (!m->column[q])
			continue;
		bool used = false;
		for (size_t i = 0; i < ncols; i++)
			used |= cols[i].q == (enum fit_qty)q;
		if (!used) {
			snprintf(err, FIT_ERR_MAX, "--map %s=%s: rigfit %s does not read %s", m->logical[q],
				 m->column[q], verb, qtys[q].stem);
			return -2;
		}
	}
	struct fit_csv_req req[FIT_CSV_MAX_COLS];
	memset(req, 0, sizeof req);
	if (ncols > FIT_CSV_MAX_COLS)
		ncols = FIT_CSV_MAX_COLS;
	for (size_t i = 0; i < ncols; i++) {
		enum fit_qty q = cols[i].q;
		bool mapped = m->column[q] != NULL;
		req[i] = (struct fit_csv_req){
			.logical = mapped ? m->logical[q] : fit_qty_si_name(q),
			.column = fit_map_column(m, &cols[i]),
			.scale = mapped ? m->scale[q] : 1,
			.required = cols[i].required || mapped,
			.allow_empty = cols[i].allow_empty,
			/* the bit speed keys a row: in a sparse recording (rtctl
			 * record) the rows of other channels leave it empty */
			.sparse_key = q == FQ_OMEGA2 && cols[i].required,
		};
	}
	int rc = fit_csv_read(path, req, ncols, out, err);
	if (rc == FIT_CSV_NO_COLUMN) {
		hint(m, cols, ncols, out, err, strlen(err));
		fit_csv_free(out);
		rc = -1;
	}
	return rc;
}
