/*
 * rigtune_outputs_lib.h - the harness of the tests of rigtune's output
 * files (test_rigtune_outputs: envelope, region, no design, plots;
 * test_rigtune_freq: bode, nyquist): rigtune run on config/sim.ini with the
 * README's design case (T = 0.25 s hold, t_d = 0.5172 s, no axial delay)
 * in a private directory, its stdout and stderr kept; its JSON numbers; the
 * configuration as every program loads it; the CSV files checked against
 * their header and removed; the recommended design and `check`'s margins.
 *
 * Invariant: every file a test makes in ro_dir is removed by it, so the
 * group teardown (ro_remove_dir) fails when one is left behind.
 */
#ifndef RTRIG_TESTS_RIGTUNE_OUTPUTS_LIB_H
#define RTRIG_TESTS_RIGTUNE_OUTPUTS_LIB_H

#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>

#include <cmocka.h>

#include "tools/rigsim/offline.h"

#define RO_OUT_MAX (1 << 20)
#define RPM_PER_RAD_S (60.0 / (2.0 * M_PI))

extern char ro_dir[64];                        /* the tests' private directory */
extern char ro_out[RO_OUT_MAX], ro_err[RO_OUT_MAX]; /* the last run's stdout, stderr */

/* Runs `rigtune VERB -c config/sim.ini --set ... (the design case) ARGS...`
 * (ARGS NULL-terminated); `sets` false leaves the telemetry as the file has
 * it. Returns the exit status. */
int ro_rigtune(const char *gnuplot, bool sets, const char *verb, ...);
/* A number of the last run's JSON, or the test fails. */
double ro_num(const char *path);
/* config/sim.ini with the design case's overrides. */
const struct offline_config *ro_config(void);

#define CSV_COLS 16

struct ro_csv {
	int ncol;
	size_t nrow;
	double *v; /* nrow x ncol; NAN for an empty field */
};

#define AT(c, r, k) ((c)->v[(size_t)(r) * (size_t)(c)->ncol + (size_t)(k)])

/* Reads path, whose first line must be `head`; every other line has as many
 * fields, each a number or empty. Removes the file. */
void ro_csv_read(struct ro_csv *c, const char *path, const char *head);
void ro_csv_free(struct ro_csv *c);
void ro_path_of(char *buf, size_t n, const char *prefix, const char *suffix);
void ro_remove_file(const char *prefix, const char *suffix);

struct ro_margins {
	double gm_up, w_gm_up, gm_down, w_gm_down, pm, w_pm;
};

struct ro_design {
	double k, zc;
	char ks[32], zcs[32];
	double wn, hold_s, t_d_s;
	struct ro_margins exact, pade2;
	int p_rhp; /* open-loop right-half-plane poles, as check counts them */
};

/* rigtune's recommendation for the design case, then `check K ZC` on it
 * (run once, kept). */
const struct ro_design *ro_design(void);

/* a2_SI + c2 at (F, RPM) from the rock-bit law without its smoothing
 * factor (PHYSICS.md, Linearisation). */
double ro_damping_cf(const struct plant_params *p, double wob_n, double rpm);

/* The group setup and teardown (cmocka's signature): ro_dir made, and
 * removed (failing when a file was left in it). */
int ro_make_dir(void **state);
int ro_remove_dir(void **state);

#endif
