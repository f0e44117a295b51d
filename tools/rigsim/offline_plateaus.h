/*
 * offline_plateaus.h - the sweep's plateau table as CSV, the file rigfit
 * reads: one row per plateau of the controller's identification sweep, set
 * points and the means and standard deviations recorded on it, SI units in
 * the column names (the top speed set point also in RPM). The same table
 * `rtctl sweep` writes from the live rig.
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

/* Writes the header and the n rows. 0, or -1 (errno) on a write error. */
int plateaus_write_csv(FILE *f, const struct ctl_plateau *p, size_t n, const char *source);

#endif
