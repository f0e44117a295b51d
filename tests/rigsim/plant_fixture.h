/*
 * plant_fixture.h - helpers shared by the plant model's tests: parameters
 * from the schema defaults, closed forms written out independently of the
 * library, and the analysis of simulated signals (oscillation peaks and
 * their growth rate, limit-cycle period and stick-slip severity).
 *
 * The closed forms here deliberately do not call the library, so a test
 * that compares the library with them can fail.
 */
#ifndef RTRIG_TESTS_RIGSIM_PLANT_FIXTURE_H
#define RTRIG_TESTS_RIGSIM_PLANT_FIXTURE_H

#include <math.h>
#include <stddef.h>

#include "tools/rigsim/plant.h"

#define PF_RAD_S_PER_RPM (2.0 * M_PI / 60.0)

/* PHYSICS.md defaults (through the schema), noise off, prescribed force. */
void pf_params(struct plant_params *p);

/* Initialises *pl with *p, failing the test on refusal. */
void pf_init(struct plant *pl, const struct plant_params *p);

/* The rock-bit law written out from PHYSICS.md (N, RPM, N·m). */
double pf_law_nm(double mu, double a, double b, double rpm0, double f_n, double rpm);

/* Local maxima of a uniformly sampled signal, refined by a parabola. */
struct pf_peaks {
	size_t n;
	double *t_s, *v;
};
void pf_find_peaks(const double *x, size_t n, double t0_s, double dt_s, struct pf_peaks *pk);
void pf_free_peaks(struct pf_peaks *pk);

/* Least-squares slope of ln(v) against t over the peaks: growth rate, 1/s. */
double pf_log_slope(const struct pf_peaks *pk);

/* Limit cycle over [t_from, t_to] of a uniformly sampled omega2: whole
 * cycles between the first and last upward crossings of `level`. */
struct pf_cycle {
	int ncycles;
	double period_s;  /* mean period of the whole cycles */
	double mean_rad_s, min_rad_s, max_rad_s; /* over the whole cycles */
	double sss;       /* (max - min) / (2 mean) */
};
int pf_limit_cycle(const double *w, size_t n, double t0_s, double dt_s, double level,
		   struct pf_cycle *c);

/* SSS as PHYSICS.md defines it over a plain window [i0, i1) of samples. */
double pf_sss_window(const double *w, size_t i0, size_t i1);

/* Seconds of CPU time used by this process. */
double pf_cpu_s(void);

#endif
