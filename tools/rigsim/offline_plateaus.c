/*
 * offline_plateaus.c - see offline_plateaus.h. Invariant: the header and
 * the rows list the same columns (PLATEAU_CSV_COLUMNS).
 */
#include <math.h>

#include "tools/rigsim/offline_plateaus.h"

int plateaus_write_csv(FILE *f, const struct ctl_plateau *p, size_t n, const char *source,
		       const char *coupling)
{
	if (fprintf(f, "# sweep plateaus from %s; SI units in column names\n", source) < 0)
		return -1;
	if (coupling && fprintf(f, "# " PLATEAU_CSV_COUPLING_KEY " = %s\n", coupling) < 0)
		return -1;
	if (fprintf(f, "%s\n", PLATEAU_CSV_COLUMNS) < 0)
		return -1;
	for (size_t i = 0; i < n; i++) {
		const struct ctl_plateau *q = &p[i];
		if (fprintf(f,
			    "%u,%s,%.6g,%.9g,%.9g,%.9g,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
			    "%.9g,%u,%u,%u,%d\n",
			    q->index, q->axial == CTL_SWEEP_AXIAL_FEED ? "feed" : "wob",
			    q->omega_sp_rad_s * 60 / (2 * M_PI), q->omega_sp_rad_s, q->wob_sp_n,
			    q->feed_sp_m_s, (double)q->t_begin_ns * 1e-9, (double)q->t_end_ns * 1e-9,
			    q->omega2_mean_rad_s, q->omega2_std_rad_s, q->omega1_mean_rad_s,
			    q->omega1_std_rad_s, q->wob_mean_n, q->wob_std_n, q->tob_mean_nm,
			    q->tob_std_nm, q->n_omega2, q->n_omega1, q->n_load, q->complete ? 1 : 0) < 0)
			return -1;
	}
	return 0;
}
