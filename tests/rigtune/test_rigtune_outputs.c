/*
 * test_rigtune_outputs.c - what rigtune's plotting verbs write (the binary
 * RIGTUNE_BIN run on config/sim.ini), judged against references worked out
 * apart from the program: PHYSICS.md's closed forms on the configured
 * parameters, the library's linearisation, and `rigtune check K ZC` run on
 * its own. The design case is the README's (T = 0.25 s hold, t_d = 0.5172 s,
 * no axial delay, 50 N, 100 RPM); the design is the one rigtune recommends.
 *  - envelope: the CSV columns and grid; every point's growth rate and
 *    damping ratio against -(a2_SI + c2)/(2 J2) and (a2_SI + c2)/(2 sqrt(k_t
 *    J2)) (within the smoothing's bound); stable exactly where the RPM is
 *    above the closed-form boundary [-c2 (2 pi/60) / (b mu F^a)]^(1/(b-1));
 *    the boundary file against it (235.6 RPM at 50 N), the 50 N row on a
 *    0.5 RPM grid flipping between the two points around it; --closed at the
 *    operating point against `check`'s decay rate.
 *  - bode: the columns; exact minus Padé-2 equals the closed form of the
 *    two hold-and-delay models at every frequency (so they agree at low
 *    frequency and part at high: below 0.1 omega_n within 0.01 dB and
 *    0.01 deg, at the top by at least the delay's phase less what Padé-2 can
 *    lag, near 2 pi/T the exact hold's zero); the gain and phase crossovers
 *    read off each pair of columns bracket `check`'s phase margin and gain
 *    margins (both ways) and their frequencies, exact and Padé-2.
 *  - nyquist: the same frequencies and response as bode's; the crossings of
 *    the negative real axis at -1/GM_up and -GM_down (exact and Padé-2); the
 *    encirclements they count give Z = N + P = 0 with P = 2 from the
 *    linearisation.
 *  - region: the columns and rows; the recommended design in an interval
 *    marked stable, K = 0 (the open loop) in one marked unstable with P
 *    right-half-plane poles on every row; `check` agrees with both marks.
 *  - no design: with t_d = 10 s rigtune says "no stabilising design exists
 *    ..." (text and JSON, the window named) and exits 1; region marks no
 *    interval stable there either.
 *  - plots: each verb's PNG starts with the PNG signature (skipped, saying
 *    why, when gnuplot is missing).
 */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/rigtune/json_min.h"
#include "tests/rigtune/rigtune_exec.h"
#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigsim/offline.h"
#include "tools/rigsim/plant_linear.h"

#ifndef RIGTUNE_BIN
#error "RIGTUNE_BIN must name the rigtune binary"
#endif

#define OUT_MAX (1 << 20)
#define RPM_PER_RAD_S (60.0 / (2.0 * M_PI))

static char dir[64];
static char out[OUT_MAX], err[OUT_MAX];

/* The README's design case, as --set overrides of config/sim.ini. */
static const char *const design_sets[] = { "telemetry.hold=true", "telemetry.hold_period_s=0.25",
					   "telemetry.delay=direct", "telemetry.delay_s=0.5172",
					   "telemetry.axial_delay=off" };
#define NSETS (sizeof design_sets / sizeof design_sets[0])

/* Runs `rigtune VERB -c config/sim.ini --set ... (the design case) ARGS...`
 * (ARGS NULL-terminated); `sets` false leaves the telemetry as the file has
 * it. Returns the exit status; stdout in out, stderr in err. */
static int rigtune(const char *gnuplot, bool sets, const char *verb, ...)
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
	return rx_run(RIGTUNE_BIN, dir, gnuplot, argv, out, err, OUT_MAX);
}

static double num(const char *path)
{
	double v;
	if (!json_number(out, path, &v)) {
		print_error("%s: not a number in\n", path);
		tu_print_text(stderr, out);
		fail();
	}
	return v;
}

/* config/sim.ini with the design case's overrides, loaded as every program
 * loads it. */
static const struct offline_config *config(void)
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

#define CSV_COLS 16

struct csv {
	int ncol;
	size_t nrow;
	double *v; /* nrow x ncol; NAN for an empty field */
};

#define AT(c, r, k) ((c)->v[(size_t)(r) * (size_t)(c)->ncol + (size_t)(k)])

/* Reads path, whose first line must be `head`; every other line has as many
 * fields, each a number or empty. Removes the file. */
static void csv_read(struct csv *c, const char *path, const char *head)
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

static void csv_free(struct csv *c)
{
	free(c->v);
	c->v = NULL;
}

static void path_of(char *buf, size_t n, const char *prefix, const char *suffix)
{
	snprintf(buf, n, "%s%s", prefix, suffix);
}

static void remove_file(const char *prefix, const char *suffix)
{
	char p[160];
	path_of(p, sizeof p, prefix, suffix);
	unlink(p);
}

/* ---- the design ---------------------------------------------------------- */

struct margins {
	double gm_up, w_gm_up, gm_down, w_gm_down, pm, w_pm;
};

struct design {
	double k, zc;
	char ks[32], zcs[32];
	double wn, hold_s, t_d_s;
	struct margins exact, pade2;
	int p_rhp; /* open-loop right-half-plane poles, as check counts them */
};

static void read_margins(const char *key, struct margins *m)
{
	char p[96];
#define M(field, name)                                                                       \
	snprintf(p, sizeof p, "design.%s.%s", key, name);                                    \
	m->field = num(p)
	M(gm_up, "gain_margin_up");
	M(w_gm_up, "w_gain_margin_up_rad_s");
	M(gm_down, "gain_margin_down");
	M(w_gm_down, "w_gain_margin_down_rad_s");
	M(pm, "phase_margin_deg");
	M(w_pm, "w_phase_margin_rad_s");
#undef M
}

/* rigtune's recommendation for the design case, then `check K ZC` on it. */
static const struct design *design(void)
{
	static struct design d;
	static bool have;
	if (have)
		return &d;
	assert_int_equal(rigtune(NULL, true, NULL, "--json", NULL), 0);
	bool exists = false;
	assert_true(json_bool(out, "recommended.exists", &exists) && exists);
	d.k = num("recommended.k_n_s2_per_rad");
	d.zc = num("recommended.zc_per_s");
	snprintf(d.ks, sizeof d.ks, "%.17g", d.k);
	snprintf(d.zcs, sizeof d.zcs, "%.17g", d.zc);
	assert_int_equal(rigtune(NULL, true, "check", d.ks, d.zcs, "--json", NULL), 0);
	bool stable = false;
	assert_true(json_bool(out, "design.stable", &stable) && stable);
	d.wn = num("linearisation.wn_rad_s");
	d.hold_s = num("loop.hold_s");
	d.t_d_s = num("loop.t_d_s");
	d.p_rhp = (int)num("design.exact.rhp_open_loop_poles");
	read_margins("exact", &d.exact);
	read_margins("pade2", &d.pade2);
	print_message("design K = %.6g N s^2/rad, zc = %.6g 1/s: exact GM up %.4g at %.4g, "
		      "down %.4g at %.4g rad/s, PM %.4g deg at %.4g rad/s\n",
		      d.k, d.zc, d.exact.gm_up, d.exact.w_gm_up, d.exact.gm_down,
		      d.exact.w_gm_down, d.exact.pm, d.exact.w_pm);
	have = true;
	return &d;
}

/* ---- closed forms (PHYSICS.md) -------------------------------------------- */

/* a2_SI + c2 at (F, RPM) from the rock-bit law without its smoothing factor
 * (PHYSICS.md, Linearisation). */
static double damping_cf(const struct plant_params *p, double wob_n, double rpm)
{
	const double tau0 = p->rock.mu * pow(wob_n, p->rock.a) * pow(rpm, p->rock.b);
	return p->rock.b * tau0 / (rpm / RPM_PER_RAD_S) + p->rig.c2_nms_rad;
}

/* The RPM where a2_SI + c2 = 0 at F. */
static double boundary_cf(const struct plant_params *p, double wob_n)
{
	const double r = -p->rig.c2_nms_rad * (2.0 * M_PI / 60.0) /
			 (p->rock.b * p->rock.mu * pow(wob_n, p->rock.a));
	return pow(r, 1.0 / (p->rock.b - 1.0));
}

/* How far the smoothed law's d tau/d omega is from the closed form's: the
 * factor (1 - e^(-x)), x = RPM/RPM0, adds e^(-x) (1 + x/|b|) of |a2_SI|. */
static double smoothing_bound(const struct plant_params *p, double wob_n, double rpm)
{
	const double x = rpm / p->rock.rpm0_rpm;
	const double a2 = fabs(damping_cf(p, wob_n, rpm) - p->rig.c2_nms_rad);
	return a2 * exp(-x) * (1.0 + x / fabs(p->rock.b));
}

/* ---- envelope ------------------------------------------------------------- */

#define ENV_HEAD "wob_n,rpm,growth_rate_per_s,zeta,stable,cl_abscissa_per_s"

static void test_envelope_boundary(void **state)
{
	(void)state;
	const struct plant_params *p = &config()->plant;
	assert_true(p->rock.b < 0.0); /* velocity weakening: a boundary exists */
	const double j2 = p->rig.j2_kg_m2, kt = p->rig.k_t_nm_rad;
	char prefix[96], csv[160], bnd[160];
	snprintf(prefix, sizeof prefix, "%s/env", dir);
	path_of(csv, sizeof csv, prefix, ".csv");
	path_of(bnd, sizeof bnd, prefix, "-boundary.csv");
	assert_int_equal(rigtune(NULL, false, "envelope", "-o", prefix, "--no-plot", "--wob-range",
				 "10:100:10", "--rpm-range", "50:600:12", NULL),
			 0);
	struct csv e, b;
	csv_read(&e, csv, ENV_HEAD);
	csv_read(&b, bnd, "wob_n,rpm_boundary");
	assert_int_equal(e.nrow, 10 * 12);
	for (size_t r = 0; r < e.nrow; r++) {
		const double wob = AT(&e, r, 0), rpm = AT(&e, r, 1);
		tf_close(wob, 10.0 + 10.0 * (double)(r / 12), 1e-9, "grid WOB");
		tf_close(rpm, 50.0 + 50.0 * (double)(r % 12), 1e-9, "grid RPM");
		/* the closed form's premises: off the end stop (k = k_t), underdamped */
		const double tau0 = p->rock.mu * pow(wob, p->rock.a) * pow(rpm, p->rock.b);
		assert_true(tau0 / kt < p->rig.stop_windup_rad);
		const double d = damping_cf(p, wob, rpm);
		assert_true(d * d < 4.0 * kt * j2);
		/* the smoothing's bound, and the CSV's 9 significant digits */
		const double tol = smoothing_bound(p, wob, rpm) * 1.01;
		const double s_cf = -d / (2.0 * j2), z_cf = d / (2.0 * sqrt(kt * j2));
		tf_close(AT(&e, r, 2), s_cf, tol / (2.0 * j2) + 1e-8 * fabs(s_cf), "growth rate");
		tf_close(AT(&e, r, 3), z_cf, tol / (2.0 * sqrt(kt * j2)) + 1e-8 * fabs(z_cf),
			 "damping ratio");
		const bool stable = rpm > boundary_cf(p, wob);
		if ((AT(&e, r, 4) == 1.0) != stable)
			print_error("%g N, %g RPM: stable %g, closed-form boundary %.4f RPM\n", wob,
				    rpm, AT(&e, r, 4), boundary_cf(p, wob));
		assert_true(AT(&e, r, 4) == (stable ? 1.0 : 0.0));
		assert_true(isnan(AT(&e, r, 5))); /* open loop: no closed-loop column */
	}
	/* one boundary per WOB row, all inside 50..600 RPM here */
	assert_int_equal(b.nrow, 10);
	for (size_t r = 0; r < b.nrow; r++) {
		const double wob = AT(&b, r, 0), want = boundary_cf(p, wob);
		assert_true(want > 50.0 && want < 600.0);
		tf_close(wob, 10.0 + 10.0 * (double)r, 1e-9, "boundary WOB");
		tf_close(AT(&b, r, 1), want, 1e-3 + smoothing_bound(p, wob, want), "boundary RPM");
		if (wob == 50.0) {
			print_message("boundary at 50 N: %.4f RPM (closed form %.4f)\n",
				      AT(&b, r, 1), want);
			tf_close(want, 235.6, 0.05, "the README's 235.6 RPM at 50 N");
			/* the library's linearisation crosses there too */
			struct plant_linear lo, hi;
			assert_int_equal(plant_linearise(&p->rig, &p->rock, 50.0, want - 0.01, &lo),
					 0);
			assert_int_equal(plant_linearise(&p->rig, &p->rock, 50.0, want + 0.01, &hi),
					 0);
			assert_true(!lo.stable && hi.stable);
		}
	}
	csv_free(&e);
	csv_free(&b);
	/* 50 N on a 0.5 RPM grid: unstable up to the last point below the
	 * boundary, stable from the first above */
	assert_int_equal(rigtune(NULL, false, "envelope", "-o", prefix, "--no-plot", "--wob-range",
				 "45:50:2", "--rpm-range", "230:240:21", NULL),
			 0);
	csv_read(&e, csv, ENV_HEAD);
	csv_read(&b, bnd, "wob_n,rpm_boundary");
	assert_int_equal(e.nrow, 2 * 21);
	const double b45 = boundary_cf(p, 45.0), b50 = boundary_cf(p, 50.0);
	assert_true(b45 < 230.0 && b50 > 230.0 && b50 < 240.0); /* only 50 N's inside */
	int flips = 0;
	for (size_t r = 21; r < 42; r++) {
		tf_close(AT(&e, r, 0), 50.0, 1e-12, "WOB");
		assert_true(AT(&e, r, 4) == (AT(&e, r, 1) > b50 ? 1.0 : 0.0));
		flips += r > 21 && AT(&e, r, 4) != AT(&e, r - 1, 4);
	}
	assert_int_equal(flips, 1);
	assert_int_equal(b.nrow, 1);
	tf_close(AT(&b, 0, 0), 50.0, 1e-12, "boundary WOB");
	tf_close(AT(&b, 0, 1), b50, 1e-3, "boundary RPM at 50 N");
	csv_free(&e);
	csv_free(&b);
	remove_file(prefix, ".gp");
}

/* --closed: the design in the loop at the operating point, as check has it. */
static void test_envelope_closed(void **state)
{
	(void)state;
	const struct design *d = design();
	assert_int_equal(rigtune(NULL, true, "check", d->ks, d->zcs, "--wob", "50", "--rpm", "100",
				 "--json", NULL),
			 0);
	const double decay = num("design.exact.decay_rate_per_s");
	char prefix[96], csv[160];
	snprintf(prefix, sizeof prefix, "%s/envc", dir);
	path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(rigtune(NULL, true, "envelope", "--closed", "--k", d->ks, "--zc", d->zcs,
				 "-o", prefix, "--no-plot", "--wob-range", "40:50:2", "--rpm-range",
				 "100:150:2", NULL),
			 0);
	struct csv e;
	csv_read(&e, csv, ENV_HEAD);
	assert_int_equal(e.nrow, 4);
	/* row 2: 50 N, 100 RPM */
	tf_close(AT(&e, 2, 0), 50.0, 1e-12, "WOB");
	tf_close(AT(&e, 2, 1), 100.0, 1e-12, "RPM");
	assert_true(AT(&e, 2, 2) > 0.0); /* the open loop grows there ... */
	assert_true(AT(&e, 2, 4) == 1.0); /* ... the closed loop is stable */
	tf_close(AT(&e, 2, 5), -decay, 1e-6, "closed-loop abscissa");
	csv_free(&e);
	remove_file(prefix, "-boundary.csv");
	remove_file(prefix, ".gp");
}

/* ---- bode ----------------------------------------------------------------- */

#define BODE_HEAD "w_rad_s,mag_db,phase_deg,mag_db_pade2,phase_deg_pade2"
#define NYQ_HEAD "w_rad_s,re,im,re_pade2,im_pade2"

static double wrap180(double deg)
{
	double x = fmod(deg + 180.0, 360.0);
	if (x <= 0.0)
		x += 360.0;
	return x - 180.0; /* (-180, 180] */
}

/* The exact hold and delay over the paper's Padé-2 of each, at j w: the
 * loop's other factors are common to both columns. */
static void hold_delay_ratio(double w, double hold_s, double tau_s, double *db, double *deg)
{
	const double complex s = I * w;
	const double complex zoh = (1.0 - cexp(-s * hold_s)) / (s * hold_s);
	const double complex zoh2 = 12.0 / (hold_s * hold_s * s * s + 6.0 * hold_s * s + 12.0);
	const double complex dl2 = (tau_s * tau_s * s * s - 6.0 * tau_s * s + 12.0) /
				   (tau_s * tau_s * s * s + 6.0 * tau_s * s + 12.0);
	const double complex r = zoh * cexp(-s * tau_s) / (zoh2 * dl2);
	*db = 20.0 * log10(cabs(r));
	*deg = carg(r) * 180.0 / M_PI;
}

/* The reported value lies between two samples (in either order), within
 * slack. */
static void bracketed(double v, double a, double b, double slack, const char *what)
{
	if (!(v >= fmin(a, b) - slack && v <= fmax(a, b) + slack)) {
		print_error("%s: %.10g not between the samples %.10g and %.10g\n", what, v, a, b);
		fail();
	}
}

/* Margins read off one pair of Bode columns (magnitude mc, phase pc) and
 * compared with check's: the crossover with the smallest |PM| and the
 * -180 deg (mod 360) crossings with the smallest critical gain above 1 and
 * the largest below 1, each bracketed by its two samples. */
static void bode_margins(const struct csv *c, int mc, int pc, const struct margins *m,
			 const char *model)
{
	size_t gc = 0, up = 0, down = 0;
	double gc_pm = INFINITY, up_k = INFINITY, down_k = 0.0;
	for (size_t r = 0; r + 1 < c->nrow; r++) {
		const double m0 = AT(c, r, mc), m1 = AT(c, r + 1, mc);
		const double p0 = AT(c, r, pc), p1 = AT(c, r + 1, pc);
		if ((m0 > 0.0) != (m1 > 0.0)) {
			const double f = m0 / (m0 - m1), pm = wrap180(180.0 + p0 + f * (p1 - p0));
			if (fabs(pm) < fabs(gc_pm)) {
				gc_pm = pm;
				gc = r;
			}
		}
		if (floor((p0 + 180.0) / 360.0) != floor((p1 + 180.0) / 360.0)) {
			const double t = (p0 + 180.0) / 360.0, u = (p1 + 180.0) / 360.0;
			const double target = floor(fmax(t, u)); /* the multiple crossed */
			const double f = (target - t) / (u - t);
			const double k = pow(10.0, -(m0 + f * (m1 - m0)) / 20.0);
			if (k > 1.0 && k < up_k) {
				up_k = k;
				up = r;
			}
			if (k < 1.0 && k > down_k) {
				down_k = k;
				down = r;
			}
		}
	}
	char what[96];
	assert_true(isfinite(gc_pm) && isfinite(up_k) && down_k > 0.0);
	snprintf(what, sizeof what, "%s phase margin (deg)", model);
	bracketed(m->pm, wrap180(180.0 + AT(c, gc, pc)), wrap180(180.0 + AT(c, gc + 1, pc)), 1e-6,
		  what);
	snprintf(what, sizeof what, "%s phase margin frequency", model);
	bracketed(m->w_pm, AT(c, gc, 0), AT(c, gc + 1, 0), 0.0, what);
	snprintf(what, sizeof what, "%s gain margin up (dB)", model);
	bracketed(-20.0 * log10(m->gm_up), AT(c, up, mc), AT(c, up + 1, mc), 1e-6, what);
	snprintf(what, sizeof what, "%s gain margin up frequency", model);
	bracketed(m->w_gm_up, AT(c, up, 0), AT(c, up + 1, 0), 0.0, what);
	snprintf(what, sizeof what, "%s gain margin down (dB)", model);
	bracketed(20.0 * log10(m->gm_down), AT(c, down, mc), AT(c, down + 1, mc), 1e-6, what);
	snprintf(what, sizeof what, "%s gain margin down frequency", model);
	bracketed(m->w_gm_down, AT(c, down, 0), AT(c, down + 1, 0), 0.0, what);
	print_message("%s from the CSV: PM %.4g deg between %.4g and %.4g rad/s, GM up %.4g "
		      "between %.4g and %.4g, GM down %.4g between %.4g and %.4g rad/s\n",
		      model, gc_pm, AT(c, gc, 0), AT(c, gc + 1, 0), up_k, AT(c, up, 0),
		      AT(c, up + 1, 0), 1.0 / down_k, AT(c, down, 0), AT(c, down + 1, 0));
}

/* The measurement path's delay t_d + t_smp (tune_rig.h: half the gyro's
 * sample period and half the control period), from the configuration. */
static double tau_of_config(void)
{
	const struct offline_config *c = config();
	return c->ctl.telemetry.delay_s + 0.5 / c->plant.sensors.gyro_rate_hz +
	       0.5 * c->ctl.control.period_s;
}

static void run_freq(const char *verb, const char *prefix, const char *head, struct csv *c)
{
	char csv[160];
	path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(rigtune(NULL, true, verb, "-o", prefix, "--no-plot", "--json", NULL), 0);
	char src[32];
	assert_true(json_string(out, "design_source", src, sizeof src));
	assert_string_equal(src, "recommended"); /* sim.ini has K = 0 */
	const struct design *d = design();
	tf_close(num("design.k_n_s2_per_rad"), d->k, 0.0, "design K");
	tf_close(num("design.zc_per_s"), d->zc, 0.0, "design zc");
	const double rows = num("rows");
	csv_read(c, csv, head);
	assert_true((double)c->nrow == rows);
	/* 0.02 to 20 omega_n, increasing, at least 200 points a decade */
	assert_true(AT(c, 0, 0) >= 0.02 * d->wn * (1.0 - 1e-12));
	assert_true(AT(c, c->nrow - 1, 0) <= 20.0 * d->wn * (1.0 + 1e-12));
	assert_true(AT(c, c->nrow - 1, 0) / AT(c, 0, 0) >= 1000.0 / pow(10.0, 2.0 / 200.0));
	for (size_t r = 1; r < c->nrow; r++) {
		const double q = AT(c, r, 0) / AT(c, r - 1, 0);
		assert_true(q > 1.0 && q <= pow(10.0, 1.0 / 200.0) * (1.0 + 1e-9));
	}
	remove_file(prefix, ".gp");
}

static void test_bode(void **state)
{
	(void)state;
	const struct design *d = design();
	const double T = config()->ctl.telemetry.hold_period_s, tau = tau_of_config();
	tf_close(d->hold_s, T, 0.0, "hold");
	tf_close(d->t_d_s, config()->ctl.telemetry.delay_s, 0.0, "t_d");
	char prefix[96];
	snprintf(prefix, sizeof prefix, "%s/bode", dir);
	struct csv c;
	run_freq("bode", prefix, BODE_HEAD, &c);
	size_t near_zero = 0;
	for (size_t r = 0; r < c.nrow; r++) {
		const double w = AT(&c, r, 0);
		const double dm = AT(&c, r, 1) - AT(&c, r, 3), dp = AT(&c, r, 2) - AT(&c, r, 4);
		double want_db, want_deg;
		hold_delay_ratio(w, T, tau, &want_db, &want_deg);
		/* 9 significant digits of a phase near -2500 deg: 1e-5 */
		tf_close(dm, want_db, 1e-4, "exact minus Padé-2 magnitude (dB)");
		tf_close(wrap180(dp - want_deg), 0.0, 1e-4, "exact minus Padé-2 phase (deg)");
		if (w <= 0.1 * d->wn) {
			tf_close(dm, 0.0, 0.01, "low-frequency magnitude difference (dB)");
			tf_close(dp, 0.0, 0.01, "low-frequency phase difference (deg)");
		}
		if (fabs(w - 2.0 * M_PI / T) < fabs(AT(&c, near_zero, 0) - 2.0 * M_PI / T))
			near_zero = r;
	}
	/* the exact hold has a zero at 2 pi/T, its Padé-2 none */
	assert_true(AT(&c, near_zero, 1) - AT(&c, near_zero, 3) < -20.0);
	/* at the top the exact phase has fallen by w (tau + T/2) and up to 180
	 * deg at each zero of the hold passed; Padé-2 lags at most 360 deg
	 * (delay) + 180 deg (hold) */
	const size_t top = c.nrow - 1;
	const double wt = AT(&c, top, 0);
	const double bound = wt * (tau + T / 2.0) * 180.0 / M_PI - 540.0 -
			     180.0 * floor(wt * T / (2.0 * M_PI));
	print_message("at %.4g rad/s Padé-2 leads the exact phase by %.1f deg (bound %.1f)\n", wt,
		      AT(&c, top, 4) - AT(&c, top, 2), bound);
	assert_true(AT(&c, top, 4) - AT(&c, top, 2) >= bound);
	assert_true(bound > 360.0);
	bode_margins(&c, 1, 2, &d->exact, "exact");
	bode_margins(&c, 3, 4, &d->pade2, "Padé-2");
	csv_free(&c);
}

/* ---- nyquist -------------------------------------------------------------- */

/* Crossings of the negative real axis by (re, im) columns rc, ic,
 * interpolated along the chord of their two samples: the one in (-1, 0)
 * farthest left must be -1/gm_up, the one left of -1 nearest it -gm_down,
 * each within the chord's length and at a frequency between the samples'
 * (the crossing's re need not lie between the samples' re: near a loop's
 * leftmost point re is stationary). Returns the net clockwise encirclements
 * of -1 the upper half counts (crossings left of -1: upward is clockwise). */
static int nyquist_crossings(const struct csv *c, int rc, int ic, const struct margins *m,
			     const char *model)
{
	size_t in = 0, outr = 0;
	double in_re = 0.0, out_re = -INFINITY;
	int cw = 0;
	for (size_t r = 0; r + 1 < c->nrow; r++) {
		const double i0 = AT(c, r, ic), i1 = AT(c, r + 1, ic);
		if ((i0 > 0.0) == (i1 > 0.0))
			continue;
		const double re = AT(c, r, rc) + (AT(c, r + 1, rc) - AT(c, r, rc)) * i0 / (i0 - i1);
		if (re >= 0.0)
			continue;
		if (re > -1.0 && re < in_re) {
			in_re = re;
			in = r;
		}
		if (re < -1.0) {
			cw += i1 > i0 ? 1 : -1;
			if (re > out_re) {
				out_re = re;
				outr = r;
			}
		}
	}
	char what[96];
	assert_true(in_re < 0.0 && isfinite(out_re));
	const double chord_in = hypot(AT(c, in + 1, rc) - AT(c, in, rc),
				      AT(c, in + 1, ic) - AT(c, in, ic));
	const double chord_out = hypot(AT(c, outr + 1, rc) - AT(c, outr, rc),
				       AT(c, outr + 1, ic) - AT(c, outr, ic));
	snprintf(what, sizeof what, "%s crossing at -1/GM_up", model);
	tf_close(in_re, -1.0 / m->gm_up, chord_in, what);
	bracketed(m->w_gm_up, AT(c, in, 0), AT(c, in + 1, 0), 0.0, what);
	snprintf(what, sizeof what, "%s crossing at -GM_down", model);
	tf_close(out_re, -m->gm_down, chord_out, what);
	bracketed(m->w_gm_down, AT(c, outr, 0), AT(c, outr + 1, 0), 0.0, what);
	print_message("%s: crossings at %.4f (-1/GM_up = %.4f, chord %.2g) and %.4f (-GM_down = "
		      "%.4f, chord %.2g)\n",
		      model, in_re, -1.0 / m->gm_up, chord_in, out_re, -m->gm_down, chord_out);
	return cw;
}

static void test_nyquist(void **state)
{
	(void)state;
	const struct design *d = design();
	char prefix[96];
	snprintf(prefix, sizeof prefix, "%s/nyq", dir);
	struct csv n, b;
	run_freq("nyquist", prefix, NYQ_HEAD, &n);
	snprintf(prefix, sizeof prefix, "%s/nyqbode", dir);
	run_freq("bode", prefix, BODE_HEAD, &b);
	/* the same response as bode's, in the other coordinates */
	assert_int_equal(n.nrow, b.nrow);
	for (size_t r = 0; r < n.nrow; r++) {
		assert_true(AT(&n, r, 0) == AT(&b, r, 0));
		for (int m = 0; m < 2; m++) {
			const double re = AT(&n, r, 1 + 2 * m), im = AT(&n, r, 2 + 2 * m);
			tf_close(20.0 * log10(hypot(re, im)), AT(&b, r, 1 + 2 * m), 1e-6,
				 "|L| (dB)");
			tf_close(wrap180(atan2(im, re) * 180.0 / M_PI - AT(&b, r, 2 + 2 * m)), 0.0,
				 1e-4, "arg L (deg)");
		}
	}
	csv_free(&b);
	/* GM = min(up, down) */
	const double gm = fmin(d->exact.gm_up, d->exact.gm_down);
	tf_close(gm, d->exact.gm_up, 0.0, "GM is the up side here");
	const int cw = nyquist_crossings(&n, 1, 2, &d->exact, "exact");
	const int cw2 = nyquist_crossings(&n, 3, 4, &d->pade2, "Padé-2");
	/* P from the linearisation: a2_SI + c2 < 0 and k_t > 0 put both roots of
	 * J2 s^2 + (a2_SI + c2) s + k_t in the right half plane; the WOB PI loop
	 * s^2 + k_ax kp s + k_ax ki, the hold and the delays add none. The
	 * mirror image doubles the upper half's count; L starts and ends at 0. */
	const struct plant_params *p = &config()->plant;
	const struct ctl_params *cp = &config()->ctl;
	assert_true(damping_cf(p, 50.0, 100.0) < 0.0 && p->rig.k_t_nm_rad > 0.0);
	assert_true(cp->control.wob_kp_m_s_per_n > 0.0 && cp->control.wob_ki_m_s2_per_n > 0.0);
	const int P = 2;
	assert_int_equal(d->p_rhp, P);
	assert_int_equal(2 * cw + P, 0);
	assert_int_equal(2 * cw2 + P, 0);
	csv_free(&n);
}

/* ---- region --------------------------------------------------------------- */

#define REGION_HEAD "zc_per_s,k_lo,k_hi,k_test,rhp_poles,stable,marginal,region"

static void test_region(void **state)
{
	(void)state;
	char prefix[96], csv[160];
	snprintf(prefix, sizeof prefix, "%s/region", dir);
	path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(rigtune(NULL, true, "region", "-o", prefix, "--no-plot", "--json", NULL), 0);
	bool rec = false;
	assert_true(json_bool(out, "recommended_exists", &rec) && rec);
	const double k = num("recommended_k_n_s2_per_rad"), zc = num("recommended_zc_per_s");
	const struct design *d = design();
	tf_close(k, d->k, 1e-9 * fabs(d->k), "region's recommended K");
	tf_close(zc, d->zc, 1e-9 * fabs(d->zc), "region's recommended zc");
	const int P = (int)num("rhp_open_loop_poles");
	assert_int_equal(P, d->p_rhp);
	struct csv c;
	csv_read(&c, csv, REGION_HEAD);
	remove_file(prefix, "-locus.csv");
	remove_file(prefix, ".gp");
	/* rows of constant zc, 81 by default, evenly spaced */
	double zrow[81] = { 0 };
	size_t nz = 0;
	for (size_t r = 0; r < c.nrow; r++) {
		assert_true(AT(&c, r, 1) <= AT(&c, r, 3) && AT(&c, r, 3) <= AT(&c, r, 2));
		assert_true(AT(&c, r, 5) == (AT(&c, r, 6) == 0.0 && AT(&c, r, 4) == 0.0 ? 1.0 : 0.0));
		if (nz == 0 || AT(&c, r, 0) != zrow[nz - 1]) {
			assert_true(nz < 81);
			zrow[nz++] = AT(&c, r, 0);
		}
	}
	assert_int_equal(nz, 81);
	const double dz = (zrow[80] - zrow[0]) / 80.0;
	for (size_t i = 0; i < nz; i++)
		tf_close(zrow[i], zrow[0] + dz * (double)i, 1e-9 * fabs(dz), "row spacing");
	/* the recommended design: in a stable interval of its nearest row */
	const size_t near = (size_t)lround((zc - zrow[0]) / dz);
	size_t rec_iv = c.nrow, zero_iv = 0;
	for (size_t r = 0; r < c.nrow; r++) {
		const bool on_near = AT(&c, r, 0) == zrow[near];
		if (on_near && AT(&c, r, 1) <= k && k <= AT(&c, r, 2))
			rec_iv = r;
		/* K = 0 on every row: the open loop, unstable with P poles */
		if (AT(&c, r, 1) <= 0.0 && 0.0 <= AT(&c, r, 2) && AT(&c, r, 1) < AT(&c, r, 2)) {
			zero_iv++;
			assert_true(AT(&c, r, 3) == 0.0);
			assert_true(AT(&c, r, 5) == 0.0);
			assert_int_equal((int)AT(&c, r, 4), P);
			if (on_near) {
				char zs[32];
				snprintf(zs, sizeof zs, "%.17g", AT(&c, r, 0));
				assert_int_equal(rigtune(NULL, true, "check", "0", zs, NULL), 1);
				assert_non_null(strstr(out, "verdict: UNSTABLE"));
			}
		}
	}
	assert_int_equal(zero_iv, 81);
	assert_true(rec_iv < c.nrow);
	print_message("recommended K = %.5g, zc = %.5g: row zc = %.5g, interval K %.5g..%.5g, "
		      "stable %g\n",
		      k, zc, zrow[near], AT(&c, rec_iv, 1), AT(&c, rec_iv, 2), AT(&c, rec_iv, 5));
	assert_true(AT(&c, rec_iv, 5) == 1.0);
	assert_int_equal((int)AT(&c, rec_iv, 4), 0);
	/* check agrees: the interval's test gain on that row is stable */
	char ks[32], zs[32];
	snprintf(ks, sizeof ks, "%.17g", AT(&c, rec_iv, 3));
	snprintf(zs, sizeof zs, "%.17g", zrow[near]);
	assert_int_equal(rigtune(NULL, true, "check", ks, zs, NULL), 0);
	assert_non_null(strstr(out, "verdict: STABLE"));
	csv_free(&c);
}

/* ---- no stabilising design ------------------------------------------------ */

static void test_no_design(void **state)
{
	(void)state;
	static const char want[] = "no stabilising design exists in the window K ";
	assert_int_equal(rigtune(NULL, true, NULL, "--set", "telemetry.delay_s=10", NULL), 1);
	if (!strstr(out, want)) {
		print_error("stdout lacks \"%s\":\n", want);
		tu_print_text(stderr, out);
		fail();
	}
	assert_non_null(strstr(out, "K (s + zc) cannot stabilise this loop there"));
	assert_int_equal(rigtune(NULL, true, NULL, "--set", "telemetry.delay_s=10", "--json", NULL),
			 1);
	assert_true(json_valid(out));
	bool b = true;
	assert_true(json_bool(out, "recommended.exists", &b) && !b);
	assert_true(json_bool(out, "recommended.any_stabilising", &b) && !b);
	assert_true(json_is_null(out, "recommended.k_n_s2_per_rad"));
	assert_true(json_is_null(out, "recommended.zc_per_s"));
	tf_close(num("loop.t_d_s"), 10.0, 0.0, "t_d");
	char msg[512], win[160];
	assert_true(json_string(out, "recommended.message", msg, sizeof msg));
	snprintf(win, sizeof win, "%s%.4g..%.4g N s^2/rad, zc %.4g..%.4g 1/s", want,
		 num("recommended.search.k_min"), num("recommended.search.k_max"),
		 num("recommended.search.zc_min"), num("recommended.search.zc_max"));
	if (strncmp(msg, win, strlen(win))) {
		print_error("message \"%s\", want it to start \"%s\"\n", msg, win);
		fail();
	}
	tf_close(num("recommended.search.stable_grid_points"), 0, 0, "stable grid points");
	/* the D-decomposition of the same window finds no stable interval */
	char prefix[96], csv[160];
	snprintf(prefix, sizeof prefix, "%s/region10", dir);
	path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(rigtune(NULL, true, "region", "--set", "telemetry.delay_s=10", "-o", prefix,
				 "--no-plot", NULL),
			 0);
	assert_non_null(strstr(out, "no stabilising region in the window"));
	struct csv c;
	csv_read(&c, csv, REGION_HEAD);
	assert_true(c.nrow > 0);
	for (size_t r = 0; r < c.nrow; r++)
		assert_true(AT(&c, r, 5) == 0.0);
	csv_free(&c);
	remove_file(prefix, "-locus.csv");
	remove_file(prefix, ".gp");
}

/* ---- plots ---------------------------------------------------------------- */

static void test_pngs(void **state)
{
	(void)state;
	const char *g = getenv("RIGTUNE_GNUPLOT");
	if (!(g && *g) && !tu_have_commands("gnuplot")) {
		print_message("skipped: gnuplot is not on PATH and RIGTUNE_GNUPLOT is not set "
			      "(mk/deps.sh installs gnuplot-nox)\n");
		skip();
	}
	static const char *const verbs[] = { "region", "envelope", "bode", "nyquist" };
	static const char *const extra[] = { "-locus.csv", "-boundary.csv", NULL, NULL };
	for (size_t v = 0; v < 4; v++) {
		char prefix[96], png[160];
		snprintf(prefix, sizeof prefix, "%s/plot-%s", dir, verbs[v]);
		path_of(png, sizeof png, prefix, ".png");
		const int rc = rigtune(NULL, true, verbs[v], "-o", prefix, NULL);
		if (rc != 0) {
			print_error("%s: exit %d\n", verbs[v], rc);
			tu_print_text(stderr, err);
		}
		assert_int_equal(rc, 0);
		unsigned char sig[8] = { 0 };
		FILE *f = fopen(png, "rb");
		if (!f)
			print_error("%s: %s not written\n", verbs[v], png);
		assert_non_null(f);
		assert_int_equal(fread(sig, 1, 8, f), 8);
		struct stat st;
		assert_int_equal(fstat(fileno(f), &st), 0);
		fclose(f);
		assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
		assert_true(st.st_size > 1000); /* more than a header */
		remove_file(prefix, ".png");
		remove_file(prefix, ".csv");
		remove_file(prefix, ".gp");
		if (extra[v])
			remove_file(prefix, extra[v]);
	}
}

static int make_dir(void **state)
{
	(void)state;
	snprintf(dir, sizeof dir, "/tmp/rigtune-outputs-XXXXXX");
	return mkdtemp(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
	(void)state;
	if (rmdir(dir) != 0) {
		print_error("%s: files left behind\n", dir);
		return -1;
	}
	return 0;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_envelope_boundary),
		cmocka_unit_test(test_envelope_closed),
		cmocka_unit_test(test_bode),
		cmocka_unit_test(test_nyquist),
		cmocka_unit_test(test_region),
		cmocka_unit_test(test_no_design),
		cmocka_unit_test(test_pngs),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
