/*
 * fit_report.h - the law fit's report: text (plateaus kept and dropped
 * with reasons, start, estimates with standard errors and 95% intervals,
 * goodness of fit, residuals, the INI snippet), JSON, and the residual
 * plot (PNG via gnuplot).
 *
 * Invariants: reports only read the results; units are printed with every
 * number (N, RPM, N·m; the law's own units at its boundary).
 */
#ifndef RTRIG_RIGFIT_FIT_REPORT_H
#define RTRIG_RIGFIT_FIT_REPORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "tools/rigfit/fit_law.h"
#include "tools/rigfit/fit_plateau.h"

struct fit_law_report {
	const char *source;
	bool recording;           /* plateaus found in a raw recording */
	const char *columns;      /* which column each quantity came from */
	const struct fit_plateau *p; /* every plateau or stretch */
	size_t np;
	const struct fit_law_point *pt; /* the kept ones, in order */
	const double *fitted_nm;  /* [npts] */
	size_t npts;
	const struct fit_law_result *r;
	const struct fit_law_opts *o;
	bool weighted;
	const char *why_unweighted;
	const struct fit_screen_opts *screen;
	bool have_config;
	const char *config_path;
	double config[FIT_NP];    /* mu, a, b, rpm0 of the configuration */
	const char *rpm0_from;    /* where RPM0 came from */
	const char *coupling;     /* table: the coupling its header records, "" none */
	size_t unsteady;          /* table: plateaus dropped as unsteady */
	size_t unjudged;          /* table: plateaus kept without a speed std */
};

void fit_report_law_text(FILE *f, const struct fit_law_report *R);
void fit_report_law_json(FILE *f, const struct fit_law_report *R);
/* The INI lines for [rock] (also inside the text report). */
void fit_report_law_ini(FILE *f, const struct fit_law_report *R);
/* Residuals against bit speed and against WOB. 0, or -1 with err. */
int fit_report_law_plot(const char *png, const struct fit_law_report *R, char err[FIT_ERR_MAX]);

#endif
