/*
 * offline_plateaus.h - the sweep's plateau table as CSV, the file rigfit
 * reads: one row per plateau of the controller's identification sweep, set
 * points and the means and standard deviations recorded on it, SI units in
 * the column names (the top speed set point also in RPM). The same table
 * `rtctl sweep` writes from the live rig. Comment lines first: the source,
 * then the coupling when known; tables without the coupling line (older
 * ones, rtctl's) read the same.
 */
#ifndef RTRIG_RIGSIM_OFFLINE_PLATEAUS_H
#define RTRIG_RIGSIM_OFFLINE_PLATEAUS_H

#include <stddef.h>
#include <stdio.h>

#include "rtloop/ctl_sweep.h"

#define PLATEAU_CSV_COLUMNS                                                                  \
	"plateau,axial,top_set_rpm,top_set_rad_s,wob_set_n,feed_set_m_s,t_begin_s,t_end_s,"    \
	"omega2_rad_s,omega2_std_rad_s,omega1_rad_s,omega1_std_rad_s,wob_n,wob_std_n,tob_nm," \
	"tob_std_nm,n_omega2,n_omega1,n_load,complete"

/* The comment line that records the coupling the sweep ran through, before
 * the column names: "# plant.coupling = spring" (rigfit reads it back:
 * a spring-coupled sweep stick-slips). */
#define PLATEAU_CSV_COUPLING_KEY "plant.coupling"

/* Writes the header and the n rows; coupling ("spring", "rigid") is
 * recorded on its own comment line, NULL when the writer does not know it
 * (rtctl sweep: what is mounted on the live rig is not in its data). 0, or
 * -1 (errno) on a write error. */
int plateaus_write_csv(FILE *f, const struct ctl_plateau *p, size_t n, const char *source,
		       const char *coupling);

#endif
