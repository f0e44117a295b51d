/*
 * fit_map.c - see fit_map.h. The table below is the one place that knows
 * the stems and units; a logical name is valid exactly when it is a stem
 * followed by "_" and one of its units (or the bare stem when the unit is
 * empty).
 */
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
	struct unit u[3]; /* the first is SI */
} qtys[FQ_COUNT] = {
	[FQ_T] = { "t", "t_s", { { "s", 1 }, { "ms", 1e-3 } } },
	[FQ_OMEGA1] = { "omega1", "omega1_rad_s", { { "rad_s", 1 }, { "rpm", FIT_RAD_S_PER_RPM } } },
	[FQ_OMEGA2] = { "omega2", "omega2_rad_s", { { "rad_s", 1 }, { "rpm", FIT_RAD_S_PER_RPM } } },
	[FQ_OMEGA2_STD] = { "omega2_std", "omega2_std_rad_s",
			    { { "rad_s", 1 }, { "rpm", FIT_RAD_S_PER_RPM } } },
	[FQ_WOB] = { "wob", "wob_n", { { "n", 1 }, { "kn", 1e3 } } },
	[FQ_WOB_STD] = { "wob_std", "wob_std_n", { { "n", 1 }, { "kn", 1e3 } } },
	[FQ_TOB] = { "tob", "tob_nm", { { "nm", 1 }, { "knm", 1e3 } } },
	[FQ_TOB_STD] = { "tob_std", "tob_std_nm", { { "nm", 1 }, { "knm", 1e3 } } },
	[FQ_WINDUP] = { "windup", "windup_rad",
			{ { "rad", 1 }, { "deg", 3.14159265358979323846 / 180 } } },
	[FQ_N_LOAD] = { "n_load", "n_load", { { "", 1 } } },
	[FQ_COMPLETE] = { "complete", "complete", { { "", 1 } } },
	[FQ_PLATEAU] = { "plateau", "plateau", { { "", 1 } } },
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
	return fit_csv_read(path, req, ncols, out, err);
}
