/*
 * test_rigtune_outputs.c - what rigtune's plotting verbs write (bode and
 * nyquist: test_rigtune_freq.c; the harness: rigtune_outputs_lib.h) (the binary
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
 *  - region: the columns and rows; the recommended design in an interval
 *    marked stable, K = 0 (the open loop) in one marked unstable with P
 *    right-half-plane poles on every row; `check` agrees with both marks.
 *  - no design: with t_d = 10 s rigtune says "no stabilising design exists
 *    ..." (text and JSON, the window named) and exits 1; region marks no
 *    interval stable there either.
 *  - plots: each verb's PNG starts with the PNG signature (skipped, saying
 *    why, when gnuplot is missing).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/rigtune/json_min.h"
#include "tests/rigtune/rigtune_outputs_lib.h"
#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigsim/plant_linear.h"

/* ---- closed forms (PHYSICS.md) -------------------------------------------- */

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
	const double a2 = fabs(ro_damping_cf(p, wob_n, rpm) - p->rig.c2_nms_rad);
	return a2 * exp(-x) * (1.0 + x / fabs(p->rock.b));
}

/* ---- envelope ------------------------------------------------------------- */

#define ENV_HEAD "wob_n,rpm,growth_rate_per_s,zeta,stable,cl_abscissa_per_s"

static void test_envelope_boundary(void **state)
{
	(void)state;
	const struct plant_params *p = &ro_config()->plant;
	assert_true(p->rock.b < 0.0); /* velocity weakening: a boundary exists */
	const double j2 = p->rig.j2_kg_m2, kt = p->rig.k_t_nm_rad;
	char prefix[96], csv[160], bnd[160];
	snprintf(prefix, sizeof prefix, "%s/env", ro_dir);
	ro_path_of(csv, sizeof csv, prefix, ".csv");
	ro_path_of(bnd, sizeof bnd, prefix, "-boundary.csv");
	assert_int_equal(ro_rigtune(NULL, false, "envelope", "-o", prefix, "--no-plot", "--wob-range",
				 "10:100:10", "--rpm-range", "50:600:12", NULL),
			 0);
	struct ro_csv e, b;
	ro_csv_read(&e, csv, ENV_HEAD);
	ro_csv_read(&b, bnd, "wob_n,rpm_boundary");
	assert_int_equal(e.nrow, 10 * 12);
	for (size_t r = 0; r < e.nrow; r++) {
		const double wob = AT(&e, r, 0), rpm = AT(&e, r, 1);
		tf_close(wob, 10.0 + 10.0 * (double)(r / 12), 1e-9, "grid WOB");
		tf_close(rpm, 50.0 + 50.0 * (double)(r % 12), 1e-9, "grid RPM");
		/* the closed form's premises: off the end stop (k = k_t), underdamped */
		const double tau0 = p->rock.mu * pow(wob, p->rock.a) * pow(rpm, p->rock.b);
		assert_true(tau0 / kt < p->rig.stop_windup_rad);
		const double d = ro_damping_cf(p, wob, rpm);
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
	ro_csv_free(&e);
	ro_csv_free(&b);
	/* 50 N on a 0.5 RPM grid: unstable up to the last point below the
	 * boundary, stable from the first above */
	assert_int_equal(ro_rigtune(NULL, false, "envelope", "-o", prefix, "--no-plot", "--wob-range",
				 "45:50:2", "--rpm-range", "230:240:21", NULL),
			 0);
	ro_csv_read(&e, csv, ENV_HEAD);
	ro_csv_read(&b, bnd, "wob_n,rpm_boundary");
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
	ro_csv_free(&e);
	ro_csv_free(&b);
	ro_remove_file(prefix, ".gp");
}

/* --closed: the design in the loop at the operating point, as check has it. */
static void test_envelope_closed(void **state)
{
	(void)state;
	const struct ro_design *d = ro_design();
	assert_int_equal(ro_rigtune(NULL, true, "check", d->ks, d->zcs, "--wob", "50", "--rpm", "100",
				 "--json", NULL),
			 0);
	const double decay = ro_num("design.exact.decay_rate_per_s");
	char prefix[96], csv[160];
	snprintf(prefix, sizeof prefix, "%s/envc", ro_dir);
	ro_path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(ro_rigtune(NULL, true, "envelope", "--closed", "--k", d->ks, "--zc", d->zcs,
				 "-o", prefix, "--no-plot", "--wob-range", "40:50:2", "--rpm-range",
				 "100:150:2", NULL),
			 0);
	struct ro_csv e;
	ro_csv_read(&e, csv, ENV_HEAD);
	assert_int_equal(e.nrow, 4);
	/* row 2: 50 N, 100 RPM */
	tf_close(AT(&e, 2, 0), 50.0, 1e-12, "WOB");
	tf_close(AT(&e, 2, 1), 100.0, 1e-12, "RPM");
	assert_true(AT(&e, 2, 2) > 0.0); /* the open loop grows there ... */
	assert_true(AT(&e, 2, 4) == 1.0); /* ... the closed loop is stable */
	tf_close(AT(&e, 2, 5), -decay, 1e-6, "closed-loop abscissa");
	ro_csv_free(&e);
	ro_remove_file(prefix, "-boundary.csv");
	ro_remove_file(prefix, ".gp");
}

/* ---- region --------------------------------------------------------------- */

#define REGION_HEAD "zc_per_s,k_lo,k_hi,k_test,rhp_poles,stable,marginal,region"

static void test_region(void **state)
{
	(void)state;
	char prefix[96], csv[160];
	snprintf(prefix, sizeof prefix, "%s/region", ro_dir);
	ro_path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(ro_rigtune(NULL, true, "region", "-o", prefix, "--no-plot", "--json", NULL), 0);
	bool rec = false;
	assert_true(json_bool(ro_out, "recommended_exists", &rec) && rec);
	const double k = ro_num("recommended_k_n_s2_per_rad"), zc = ro_num("recommended_zc_per_s");
	const struct ro_design *d = ro_design();
	tf_close(k, d->k, 1e-9 * fabs(d->k), "region's recommended K");
	tf_close(zc, d->zc, 1e-9 * fabs(d->zc), "region's recommended zc");
	const int P = (int)ro_num("rhp_open_loop_poles");
	assert_int_equal(P, d->p_rhp);
	struct ro_csv c;
	ro_csv_read(&c, csv, REGION_HEAD);
	ro_remove_file(prefix, "-locus.csv");
	ro_remove_file(prefix, ".gp");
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
				assert_int_equal(ro_rigtune(NULL, true, "check", "0", zs, NULL), 1);
				assert_non_null(strstr(ro_out, "verdict: UNSTABLE"));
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
	assert_int_equal(ro_rigtune(NULL, true, "check", ks, zs, NULL), 0);
	assert_non_null(strstr(ro_out, "verdict: STABLE"));
	ro_csv_free(&c);
}

/* ---- no stabilising design ------------------------------------------------ */

static void test_no_design(void **state)
{
	(void)state;
	static const char want[] = "no stabilising design exists in the window K ";
	assert_int_equal(ro_rigtune(NULL, true, NULL, "--set", "telemetry.delay_s=10", NULL), 1);
	if (!strstr(ro_out, want)) {
		print_error("stdout lacks \"%s\":\n", want);
		tu_print_text(stderr, ro_out);
		fail();
	}
	assert_non_null(strstr(ro_out, "K (s + zc) cannot stabilise this loop there"));
	assert_int_equal(ro_rigtune(NULL, true, NULL, "--set", "telemetry.delay_s=10", "--json", NULL),
			 1);
	assert_true(json_valid(ro_out));
	bool b = true;
	assert_true(json_bool(ro_out, "recommended.exists", &b) && !b);
	assert_true(json_bool(ro_out, "recommended.any_stabilising", &b) && !b);
	assert_true(json_is_null(ro_out, "recommended.k_n_s2_per_rad"));
	assert_true(json_is_null(ro_out, "recommended.zc_per_s"));
	tf_close(ro_num("loop.t_d_s"), 10.0, 0.0, "t_d");
	char msg[512], win[160];
	assert_true(json_string(ro_out, "recommended.message", msg, sizeof msg));
	snprintf(win, sizeof win, "%s%.4g..%.4g N s^2/rad, zc %.4g..%.4g 1/s", want,
		 ro_num("recommended.search.k_min"), ro_num("recommended.search.k_max"),
		 ro_num("recommended.search.zc_min"), ro_num("recommended.search.zc_max"));
	if (strncmp(msg, win, strlen(win))) {
		print_error("message \"%s\", want it to start \"%s\"\n", msg, win);
		fail();
	}
	tf_close(ro_num("recommended.search.stable_grid_points"), 0, 0, "stable grid points");
	/* the D-decomposition of the same window finds no stable interval */
	char prefix[96], csv[160];
	snprintf(prefix, sizeof prefix, "%s/region10", ro_dir);
	ro_path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(ro_rigtune(NULL, true, "region", "--set", "telemetry.delay_s=10", "-o", prefix,
				 "--no-plot", NULL),
			 0);
	assert_non_null(strstr(ro_out, "no stabilising region in the window"));
	struct ro_csv c;
	ro_csv_read(&c, csv, REGION_HEAD);
	assert_true(c.nrow > 0);
	for (size_t r = 0; r < c.nrow; r++)
		assert_true(AT(&c, r, 5) == 0.0);
	ro_csv_free(&c);
	ro_remove_file(prefix, "-locus.csv");
	ro_remove_file(prefix, ".gp");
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
		snprintf(prefix, sizeof prefix, "%s/plot-%s", ro_dir, verbs[v]);
		ro_path_of(png, sizeof png, prefix, ".png");
		const int rc = ro_rigtune(NULL, true, verbs[v], "-o", prefix, NULL);
		if (rc != 0) {
			print_error("%s: exit %d\n", verbs[v], rc);
			tu_print_text(stderr, ro_err);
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
		ro_remove_file(prefix, ".png");
		ro_remove_file(prefix, ".csv");
		ro_remove_file(prefix, ".gp");
		if (extra[v])
			ro_remove_file(prefix, extra[v]);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_envelope_boundary),
		cmocka_unit_test(test_envelope_closed),
		cmocka_unit_test(test_region),
		cmocka_unit_test(test_no_design),
		cmocka_unit_test(test_pngs),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, ro_make_dir, ro_remove_dir);
}
