/*
 * test_rigtune_freq.c - what rigtune's bode and nyquist verbs write (the
 * binary RIGTUNE_BIN on config/sim.ini, the README's design case and the
 * design rigtune recommends; harness: rigtune_outputs_lib.h), against
 * closed forms and `rigtune check K ZC` run on its own:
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
 */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigtune/json_min.h"
#include "tests/rigtune/rigtune_outputs_lib.h"
#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"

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
static void bode_margins(const struct ro_csv *c, int mc, int pc, const struct ro_margins *m,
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
	const struct offline_config *c = ro_config();
	return c->ctl.telemetry.delay_s + 0.5 / c->plant.sensors.gyro_rate_hz +
	       0.5 * c->ctl.control.period_s;
}

static void run_freq(const char *verb, const char *prefix, const char *head, struct ro_csv *c)
{
	char csv[160];
	ro_path_of(csv, sizeof csv, prefix, ".csv");
	assert_int_equal(ro_rigtune(NULL, true, verb, "-o", prefix, "--no-plot", "--json", NULL), 0);
	char src[32];
	assert_true(json_string(ro_out, "design_source", src, sizeof src));
	assert_string_equal(src, "recommended"); /* sim.ini has K = 0 */
	const struct ro_design *d = ro_design();
	tf_close(ro_num("design.k_n_s2_per_rad"), d->k, 0.0, "design K");
	tf_close(ro_num("design.zc_per_s"), d->zc, 0.0, "design zc");
	const double rows = ro_num("rows");
	ro_csv_read(c, csv, head);
	assert_true((double)c->nrow == rows);
	/* 0.02 to 20 omega_n, increasing, at least 200 points a decade */
	assert_true(AT(c, 0, 0) >= 0.02 * d->wn * (1.0 - 1e-12));
	assert_true(AT(c, c->nrow - 1, 0) <= 20.0 * d->wn * (1.0 + 1e-12));
	assert_true(AT(c, c->nrow - 1, 0) / AT(c, 0, 0) >= 1000.0 / pow(10.0, 2.0 / 200.0));
	for (size_t r = 1; r < c->nrow; r++) {
		const double q = AT(c, r, 0) / AT(c, r - 1, 0);
		assert_true(q > 1.0 && q <= pow(10.0, 1.0 / 200.0) * (1.0 + 1e-9));
	}
	ro_remove_file(prefix, ".gp");
}

static void test_bode(void **state)
{
	(void)state;
	const struct ro_design *d = ro_design();
	const double T = ro_config()->ctl.telemetry.hold_period_s, tau = tau_of_config();
	tf_close(d->hold_s, T, 0.0, "hold");
	tf_close(d->t_d_s, ro_config()->ctl.telemetry.delay_s, 0.0, "t_d");
	char prefix[96];
	snprintf(prefix, sizeof prefix, "%s/bode", ro_dir);
	struct ro_csv c;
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
	ro_csv_free(&c);
}

/* ---- nyquist -------------------------------------------------------------- */

/* Crossings of the negative real axis by (re, im) columns rc, ic,
 * interpolated along the chord of their two samples: the one in (-1, 0)
 * farthest left must be -1/gm_up, the one left of -1 nearest it -gm_down,
 * each within the chord's length and at a frequency between the samples'
 * (the crossing's re need not lie between the samples' re: near a loop's
 * leftmost point re is stationary). Returns the net clockwise encirclements
 * of -1 the upper half counts (crossings left of -1: upward is clockwise). */
static int nyquist_crossings(const struct ro_csv *c, int rc, int ic, const struct ro_margins *m,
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
	const struct ro_design *d = ro_design();
	char prefix[96];
	snprintf(prefix, sizeof prefix, "%s/nyq", ro_dir);
	struct ro_csv n, b;
	run_freq("nyquist", prefix, NYQ_HEAD, &n);
	snprintf(prefix, sizeof prefix, "%s/nyqbode", ro_dir);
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
	ro_csv_free(&b);
	/* GM = min(up, down) */
	const double gm = fmin(d->exact.gm_up, d->exact.gm_down);
	tf_close(gm, d->exact.gm_up, 0.0, "GM is the up side here");
	const int cw = nyquist_crossings(&n, 1, 2, &d->exact, "exact");
	const int cw2 = nyquist_crossings(&n, 3, 4, &d->pade2, "Padé-2");
	/* P from the linearisation: a2_SI + c2 < 0 and k_t > 0 put both roots of
	 * J2 s^2 + (a2_SI + c2) s + k_t in the right half plane; the WOB PI loop
	 * s^2 + k_ax kp s + k_ax ki, the hold and the delays add none. The
	 * mirror image doubles the upper half's count; L starts and ends at 0. */
	const struct plant_params *p = &ro_config()->plant;
	const struct ctl_params *cp = &ro_config()->ctl;
	assert_true(ro_damping_cf(p, 50.0, 100.0) < 0.0 && p->rig.k_t_nm_rad > 0.0);
	assert_true(cp->control.wob_kp_m_s_per_n > 0.0 && cp->control.wob_ki_m_s2_per_n > 0.0);
	const int P = 2;
	assert_int_equal(d->p_rhp, P);
	assert_int_equal(2 * cw + P, 0);
	assert_int_equal(2 * cw2 + P, 0);
	ro_csv_free(&n);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bode),
		cmocka_unit_test(test_nyquist),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, ro_make_dir, ro_remove_dir);
}
