/*
 * rigtune_cli.h - what the rigtune program's files share: the parsed
 * command line, the loaded context, the verbs and the reporting helpers.
 * The numerics live in tune_*.c; these files only parse, call and print.
 *
 * Exit codes (every verb): 0 success; 1 analysis failure, or the verdict
 * the verb was asked for is negative (check: unstable; summary: no
 * recommended design exists); 2 usage or configuration error.
 *
 * Invariants
 *  - Messages go to stderr as "rigtune: ..." (config errors keep cfg's
 *    "file:line: section.key: problem"); results go to stdout.
 *  - Nothing here keeps global state besides the parsed options.
 */
#ifndef RTRIG_RIGTUNE_RIGTUNE_CLI_H
#define RTRIG_RIGTUNE_RIGTUNE_CLI_H

#include <stdbool.h>
#include <stddef.h>

#include "rtloop/ctl_params.h"
#include "tools/rigsim/offline.h"
#include "tools/rigsim/plant_params.h"
#include "tools/rigtune/tune_design.h"
#include "tools/rigtune/tune_json.h"
#include "tools/rigtune/tune_rig.h"

enum { RT_OK = 0, RT_FAIL = 1, RT_USAGE = 2 };

#define RT_MAX_SETS 64
#define RT_MAX_POS 4

struct rt_range {
	bool set;
	double lo, hi;
	int n; /* steps (0: not given) */
};

struct rt_opts {
	const char *verb;
	const char *config;
	const char *sets[RT_MAX_SETS];
	size_t nsets;
	bool json, no_plot, closed, help;
	bool have_wob, have_rpm, have_k, have_zc;
	double wob_n, rpm, k, zc;
	const char *out; /* output prefix (CSV/PNG) */
	struct rt_range k_range, zc_range, wob_range, rpm_range, w_range;
	int rows, grid;
	double gm_min;
	const char *num, *den;
	double delay_s;
	const char *pos[RT_MAX_POS];
	int npos;
};

struct rt_ctx {
	struct offline_config cfg; /* every section; rigtune uses .plant and .ctl */
	struct tune_rig rig;
	struct tune_tf g;      /* the loop without the controller */
	const char *op_source; /* where the operating point came from */
};

/* Verbs. Each returns an exit code. */
int rt_summary(const struct rt_opts *o);
int rt_check(const struct rt_opts *o);
int rt_region(const struct rt_opts *o);
int rt_envelope(const struct rt_opts *o);
int rt_bode(const struct rt_opts *o);
int rt_nyquist(const struct rt_opts *o);
int rt_margins(const struct rt_opts *o);
int rt_paper(const struct rt_opts *o);

/* Help text of a verb (NULL: the overview) to stdout. False: unknown verb. */
bool rt_help(const char *verb);

/* Prints "rigtune: <message>" to stderr. */
void rt_err(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Loads the configuration and builds the loop at the operating point.
 * RT_OK, or an exit code after reporting. */
int rt_setup(const struct rt_opts *o, struct rt_ctx *c);

/* Design search options: window from the options or tune_rig_window. */
void rt_design_opts(const struct rt_opts *o, const struct rt_ctx *c, struct tune_design_opts *d);

/* The design a verb shows: --k/--zc, else the configured one, else (K = 0)
 * the recommended one. RT_OK or an exit code after reporting. */
int rt_pick_design(const struct rt_opts *o, const struct rt_ctx *c, double *k, double *zc,
		   const char **source);

/* Output prefix: o->out or "rigtune-<verb>". */
const char *rt_prefix(const struct rt_opts *o, const char *verb);

/* A gnuplot script writer: png is the image the script must write. */
typedef void (*rt_script_fn)(FILE *f, const char *png, const void *arg);

/* Writes PREFIX.gp with fn and runs gnuplot on it (making PREFIX.png).
 * RT_OK, or RT_FAIL after reporting (the CSV files are already written). */
int rt_plot(const char *prefix, rt_script_fn fn, const void *arg);

/* Opens PREFIX+suffix for writing (NULL after reporting); rt_close checks
 * every write (RT_OK or RT_FAIL after reporting). */
FILE *rt_open(const char *prefix, const char *suffix, char *path, size_t n);
int rt_close(FILE *f, const char *path);

/* Flushes stdout; RT_OK or RT_FAIL after reporting. */
int rt_finish(int code);

/* Reporting of a design (summary and check): text and JSON. */
struct rt_design_report;
int rt_design_analyse(const struct rt_ctx *c, double k, double zc, struct rt_design_report **out);
void rt_design_free(struct rt_design_report *r);
/* Stable by the exact-delay Nyquist count and, with the hold on, by the
 * sampled-data model; the decay rate is the smaller of the two models'. */
bool rt_design_stable(const struct rt_design_report *r);
double rt_design_decay(const struct rt_design_report *r);
void rt_design_print(const struct rt_design_report *r, const char *title);
void rt_design_json(struct tune_json *j, const char *key, const struct rt_design_report *r);
/* The same members, written into the object already open. */
void rt_design_json_fields(struct tune_json *j, const struct rt_design_report *r);

/* The linearisation and the loop's elements: text and JSON. */
void rt_plant_print(const struct rt_ctx *c);
void rt_plant_json(struct tune_json *j, const struct rt_ctx *c);

/* Prints p as "a s^2 - b s + c". */
void rt_print_poly(const struct tune_poly *p);

/* Number for text output: "%.4g", or "none"/"inf" for non-finite. */
const char *rt_num(char *buf, size_t n, double v);

#endif
