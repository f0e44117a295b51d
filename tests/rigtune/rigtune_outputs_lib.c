/*
 * rigtune_outputs_lib.c - what test_rigtune_outputs and test_rigtune_freq
 * share (see rigtune_outputs_lib.h): the program run on the design case,
 * its JSON numbers, the configuration as the programs load it, the CSV
 * files it writes, and the recommended design with its margins.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/rigtune/json_min.h"
#include "tests/rigtune/rigtune_exec.h"
#include "tests/rigtune/rigtune_outputs_lib.h"
#include "tests/testutil.h"
#include "tools/rigsim/plant_params.h"

#ifndef RIGTUNE_BIN
#error "RIGTUNE_BIN must name the rigtune binary"
#endif

char ro_dir[64];
char ro_out[RO_OUT_MAX], ro_err[RO_OUT_MAX];

/* The README's design case, as --set overrides of config/sim.ini. */
static const char *const design_sets[] = { "telemetry.hold=true", "telemetry.hold_period_s=0.25",
					   "telemetry.delay=direct", "telemetry.delay_s=0.5172",
					   "telemetry.axial_delay=off" };
#define NSETS (sizeof design_sets / sizeof design_sets[0])

/* Runs `rigtune VERB -c config/sim.ini --set ... (the design case) ARGS...`
 * (ARGS NULL-terminated); `sets` false leaves the telemetry as the file has
 * it. Returns the exit status; stdout in ro_out, stderr in ro_err. */
int ro_rigtune(const char *gnuplot, bool sets, const char *verb, ...)
{
	const char *argv[32];
	size_t n = 0;
	if (verb)
		argv[n++] = verb;
	argv[n++] = "-c";
	argv[n++] = "config/sim.ini";
	for (size_t i = 0; sets && i < NSETS; i++) {
		argv[n++] = "--set";
		argv[n++] = design_sets[i];
	}
	va_list ap;
	va_start(ap, verb);
	for (const char *a; (a = va_arg(ap, const char *)) != NULL;) {
		assert_true(n < 31);
		argv[n++] = a;
	}
	va_end(ap);
	argv[n] = NULL;
	return rx_run(RIGTUNE_BIN, ro_dir, gnuplot, argv, ro_out, ro_err, RO_OUT_MAX);
}

double ro_num(const char *path)
{
	double v;
	if (!json_number(ro_out, path, &v)) {
		print_error("%s: not a number in\n", path);
		tu_print_text(stderr, ro_out);
		fail();
	}
	return v;
}

/* config/sim.ini with the design case's overrides, loaded as every program
 * loads it. */
const struct offline_config *ro_config(void)
{
	static struct offline_config c;
	static bool loaded;
	if (!loaded) {
		char e[CFG_ERR_MAX];
		if (offline_config_load(&c, "config/sim.ini", design_sets, NSETS, e) < 0) {
			print_error("config/sim.ini: %s\n", e);
			fail();
		}
		loaded = true;
	}
	return &c;
}

/* ---- CSV files ---------------------------------------------------------- */

/* Reads path, whose first line must be `head`; every other line has as many
 * fields, each a number or empty. Removes the file. */
void ro_csv_read(struct ro_csv *c, const char *path, const char *head)
{
	FILE *f = fopen(path, "r");
	if (!f)
		print_error("%s was not written\n", path);
	assert_non_null(f);
	char *line = NULL;
	size_t cap = 0;
	ssize_t len = getline(&line, &cap, f);
	assert_true(len > 0);
	line[strcspn(line, "\n")] = '\0';
	if (strcmp(line, head)) {
		print_error("%s: header \"%s\", want \"%s\"\n", path, line, head);
		fail();
	}
	c->ncol = 1;
	for (const char *p = head; *p; p++)
		c->ncol += *p == ',';
	assert_true(c->ncol <= CSV_COLS);
	c->nrow = 0;
	size_t rcap = 0;
	c->v = NULL;
	while ((len = getline(&line, &cap, f)) >= 0) {
		line[strcspn(line, "\n")] = '\0';
		if (c->nrow == rcap) {
			rcap = rcap ? 2 * rcap : 256;
			c->v = realloc(c->v, rcap * (size_t)c->ncol * sizeof *c->v);
			assert_non_null(c->v);
		}
		const char *p = line;
		for (int k = 0; k < c->ncol; k++) {
			char *end;
			const double x = strtod(p, &end);
			AT(c, c->nrow, k) = end == p ? NAN : x;
			if (*end != (k + 1 < c->ncol ? ',' : '\0')) {
				print_error("%s:%zu: field %d of \"%s\"\n", path, c->nrow + 2, k + 1,
					    line);
				fail();
			}
			p = end + 1;
		}
		c->nrow++;
	}
	free(line);
	fclose(f);
	unlink(path);
}

void ro_csv_free(struct ro_csv *c)
{
	free(c->v);
	c->v = NULL;
}

void ro_path_of(char *buf, size_t n, const char *prefix, const char *suffix)
{
	snprintf(buf, n, "%s%s", prefix, suffix);
}

void ro_remove_file(const char *prefix, const char *suffix)
{
	char p[160];
	ro_path_of(p, sizeof p, prefix, suffix);
	unlink(p);
}

/* ---- the design ---------------------------------------------------------- */

static void ro_read_margins(const char *key, struct ro_margins *m)
{
	char p[96];
#define M(field, name)                                                                       \
	snprintf(p, sizeof p, "design.%s.%s", key, name);                                    \
	m->field = ro_num(p)
	M(gm_up, "gain_margin_up");
	M(w_gm_up, "w_gain_margin_up_rad_s");
	M(gm_down, "gain_margin_down");
	M(w_gm_down, "w_gain_margin_down_rad_s");
	M(pm, "phase_margin_deg");
	M(w_pm, "w_phase_margin_rad_s");
#undef M
}

/* rigtune's recommendation for the design case, then `check K ZC` on it. */
const struct ro_design *ro_design(void)
{
	static struct ro_design d;
	static bool have;
	if (have)
		return &d;
	assert_int_equal(ro_rigtune(NULL, true, NULL, "--json", NULL), 0);
	bool exists = false;
	assert_true(json_bool(ro_out, "recommended.exists", &exists) && exists);
	d.k = ro_num("recommended.k_n_s2_per_rad");
	d.zc = ro_num("recommended.zc_per_s");
	snprintf(d.ks, sizeof d.ks, "%.17g", d.k);
	snprintf(d.zcs, sizeof d.zcs, "%.17g", d.zc);
	assert_int_equal(ro_rigtune(NULL, true, "check", d.ks, d.zcs, "--json", NULL), 0);
	bool stable = false;
	assert_true(json_bool(ro_out, "design.stable", &stable) && stable);
	d.wn = ro_num("linearisation.wn_rad_s");
	d.hold_s = ro_num("loop.hold_s");
	d.t_d_s = ro_num("loop.t_d_s");
	d.p_rhp = (int)ro_num("design.exact.rhp_open_loop_poles");
	ro_read_margins("exact", &d.exact);
	ro_read_margins("pade2", &d.pade2);
	print_message("design K = %.6g N s^2/rad, zc = %.6g 1/s: exact GM up %.4g at %.4g, "
		      "down %.4g at %.4g rad/s, PM %.4g deg at %.4g rad/s\n",
		      d.k, d.zc, d.exact.gm_up, d.exact.w_gm_up, d.exact.gm_down,
		      d.exact.w_gm_down, d.exact.pm, d.exact.w_pm);
	have = true;
	return &d;
}

int ro_make_dir(void **state)
{
	(void)state;
	snprintf(ro_dir, sizeof ro_dir, "/tmp/rigtune-outputs-XXXXXX");
	return mkdtemp(ro_dir) ? 0 : -1;
}

int ro_remove_dir(void **state)
{
	(void)state;
	if (rmdir(ro_dir) != 0) {
		print_error("%s: files left behind\n", ro_dir);
		return -1;
	}
	return 0;
}

/* a2_SI + c2 at (F, RPM) from the rock-bit law without its smoothing factor
 * (PHYSICS.md, Linearisation). */
double ro_damping_cf(const struct plant_params *p, double wob_n, double rpm)
{
	const double tau0 = p->rock.mu * pow(wob_n, p->rock.a) * pow(rpm, p->rock.b);
	return p->rock.b * tau0 / (rpm / RPM_PER_RAD_S) + p->rig.c2_nms_rad;
}

