/*
 * offline_csv.h - the offline simulator's CSV: one row per control period
 * (or every Nth), columns named with their SI unit suffix, the truth first,
 * then what the sensors reported, then what the controller did. The header
 * comment line says what the file is; the column list is fixed here.
 */
#ifndef RTRIG_RIGSIM_OFFLINE_CSV_H
#define RTRIG_RIGSIM_OFFLINE_CSV_H

#include <stdio.h>

#include "rtloop/ctl_controller.h"
#include "tools/rigsim/plant.h"

struct offline_csv_row {
	double t_s;
	const struct plant_truth *truth;
	const struct plant_output *sensed;
	const struct ctl_outputs *ctl;
	const char *phase;
};

/* Writes the header; returns 0 or -1 (errno) on a write error. */
int offline_csv_header(FILE *f, const char *scenario, const char *config, int seed);
/* One row; 0 or -1 (errno). */
int offline_csv_row(FILE *f, const struct offline_csv_row *r);

#endif
