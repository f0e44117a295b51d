/*
 * fit_map.h - the logical quantities rigfit reads and how a file's columns
 * map onto them.
 *
 * A logical name is a quantity's stem and a unit suffix: t_s, t_ms,
 * omega2_rad_s, omega2_rpm, wob_n, tob_nm, windup_rad, windup_deg, ... (a
 * few counts and flags have no unit: n_load, n_omega2, complete, plateau). A mapping
 * `--map LOGICAL=COLUMN` says which column of the file holds the quantity
 * in that unit; the reader converts it to SI as it reads. Each verb lists
 * the quantities it reads with rtrig's own column names as defaults, so a
 * file written by rigsim needs no mapping and another lab's file needs one
 * per quantity whose column is named differently.
 *
 * Invariants
 *  - Inside rigfit every quantity is SI (s, rad/s, N, N·m, rad); RPM exists
 *    only in logical names and in the rock-bit law's own boundary.
 *  - A quantity is mapped at most once; a mapping of a quantity the verb
 *    does not read is refused, so a typo cannot pass unnoticed.
 */
#ifndef RTRIG_RIGFIT_FIT_MAP_H
#define RTRIG_RIGFIT_FIT_MAP_H

#include <stdbool.h>
#include <stddef.h>

#include "tools/rigfit/fit_csv.h"

#define FIT_RAD_S_PER_RPM (2.0 * 3.14159265358979323846 / 60.0)

enum fit_qty {
	FQ_T,          /* time, s */
	FQ_OMEGA1,     /* top-drive speed, rad/s */
	FQ_OMEGA2,     /* bit speed, rad/s */
	FQ_OMEGA2_STD, /* its standard deviation on a plateau, rad/s */
	FQ_WOB,        /* weight on bit, N */
	FQ_WOB_STD,
	FQ_TOB,        /* torque on bit, N·m */
	FQ_TOB_STD,
	FQ_WINDUP,     /* spring windup theta1 - theta2, rad */
	FQ_N_LOAD,     /* load-cell samples behind a plateau's means */
	FQ_N_OMEGA2,   /* bit-speed samples behind a plateau's mean and std */
	FQ_COMPLETE,   /* plateau recorded for its full time (0/1) */
	FQ_PLATEAU,    /* plateau number */
	FQ_COUNT
};

struct fit_map {
	const char *column[FQ_COUNT]; /* user's column, NULL when not mapped */
	char logical[FQ_COUNT][24];   /* the logical name the user wrote */
	double scale[FQ_COUNT];       /* that unit to SI */
};

/* One quantity a verb reads: its default column (rtrig's name, SI unit). */
struct fit_col {
	enum fit_qty q;
	const char *def_column;
	bool required;
	bool allow_empty;
};

void fit_map_init(struct fit_map *m);
/* Parses "LOGICAL=COLUMN" into m. 0, or -1 with err (a usage error). */
int fit_map_parse(struct fit_map *m, const char *arg, char err[FIT_ERR_MAX]);
/* The SI logical name of q ("omega2_rad_s"). */
const char *fit_qty_si_name(enum fit_qty q);

/* Reads path with the verb's columns under mapping m: refuses a mapping of
 * a quantity not in cols (usage: returns -2), a file problem -1 (err set
 * either way). out->col[i] is cols[i]'s data (SI), NULL when absent. A
 * column the user mapped is required even if the verb's default is not.
 * A required column that is not in the header: err goes on with the
 * columns the file has for that quantity (a logical name of it, after a
 * CHANNEL. prefix or not: xbee.omega2_rad_s) and the --map options that
 * would read every quantity of the verb from one channel (the one with
 * most of them: an rtctl recording fills only a row's own channel), or
 * points a plateau table that is a recording at --recording. */
int fit_map_read(const struct fit_map *m, const char *verb, const char *path,
		 const struct fit_col *cols, size_t ncols, struct fit_csv *out,
		 char err[FIT_ERR_MAX]);

/* Which column q was read from (for reports): the mapped or default name. */
const char *fit_map_column(const struct fit_map *m, const struct fit_col *c);

#endif
