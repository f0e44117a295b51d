/*
 * tune_paper.h - the paper's Table 1 ("Drill-string Model Parameters"),
 * both columns as printed, the bench as built [6.1], what follows from
 * k_t and J2, and each inconsistency stated with its numbers.
 *
 * Invariants
 *  - The table holds only what the paper prints (the "listed" natural
 *    frequency is kept in the paper's own unit label, "Hz"); every other
 *    number is derived here from k_t, J2 and t_d, never copied.
 *  - Findings are sentences built from the derived numbers, so a changed
 *    table entry changes the finding.
 */
#ifndef RTRIG_RIGTUNE_TUNE_PAPER_H
#define RTRIG_RIGTUNE_TUNE_PAPER_H

#include <stddef.h>

#define TUNE_PAPER_NCOLS 3
#define TUNE_PAPER_LINE 400
#define TUNE_PAPER_MAXFIND 8

struct tune_paper_col {
	const char *name;   /* "simulated (field)", ... */
	const char *source; /* where the paper gives it */
	double k_t_nm_per_rad;
	double j2_kg_m2;
	double wn_listed; /* as printed, labelled "Hz"; NAN: not given */
	double t_delay_s;
	double hold_s;
};

struct tune_paper_derived {
	double wn_rad_s;          /* sqrt(k_t / J2) */
	double wn_hz;             /* wn_rad_s / 2 pi */
	double period_s;          /* 2 pi / wn */
	double wn_td_rad;         /* wn t_delay: phase of the delay at wn */
	double listed_over_rad_s; /* listed / wn_rad_s (NAN: not listed) */
	double listed_over_hz;    /* listed / wn_hz */
};

/* The columns: [0] simulated (field), [1] experimental (bench, Table 1),
 * [2] bench as built ([6.1]: J2 = 0.011 kg m^2). */
const struct tune_paper_col *tune_paper_table(void);

void tune_paper_derive(const struct tune_paper_col *c, struct tune_paper_derived *d);

/* Writes up to max findings (sentences); returns how many. */
size_t tune_paper_findings(char out[][TUNE_PAPER_LINE], size_t max);

#endif
