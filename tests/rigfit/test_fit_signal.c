/*
 * test_fit_signal.c - the signal analyses on synthetic signals with known
 * answers: the oscillation period (zero crossings and autocorrelation) of
 * a sine and of a stick-slip-like sawtooth riding on a drift, noise that
 * must not add crossings, no period in a steady signal; the severity of
 * w2 = m + A sin (SSS = A / m exactly for a window of whole periods), its
 * torque version, the time reversed; and the free-decay analysis of an exact damped sine (both
 * estimates, c2 both ways) with its refusals (on bottom, too few cycles).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "tests/testutil.h"
#include "tools/rigfit/fit_decay.h"
#include "tools/rigfit/fit_period.h"
#include "tools/rigfit/fit_severity.h"
#include "tools/rigsim/prng.h"

#define N 20000
static double t[N], x[N], y[N], z[N];

static void test_period(void **state)
{
	(void)state;
	const double dt = 0.002, T = 0.7;
	struct prng g;
	prng_seed(&g, 11);
	for (int i = 0; i < N; i++) {
		double s = i * dt;
		x[i] = 3 + sin(2 * M_PI * s / T) + 0.1 * prng_gauss(&g);
		/* stick-slip-like: a slow sawtooth (linear rise, sudden drop) on a ramp */
		double ph = fmod(s, 1.3) / 1.3;
		y[i] = 0.05 * s + (ph < 0.8 ? ph / 0.8 : 1 - (ph - 0.8) / 0.2);
		z[i] = 1 + 0.001 * prng_gauss(&g);
	}
	struct fit_period p;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_period(x, N, dt, 5, &p, err), 0);
	print_message("  sine 0.7 s: zc %.4f s (%zu cycles), acf %.4f s\n", p.zc_period_s,
		      p.zc_cycles, p.acf_period_s);
	assert_true(fabs(p.zc_period_s - T) < 0.01);
	assert_true(fabs(p.acf_period_s - T) < 0.01);
	assert_in_range(p.zc_cycles, 55, 57); /* 40 s / 0.7 s: noise adds none */
	assert_int_equal(fit_period(y, N, dt, 5, &p, err), 0);
	print_message("  sawtooth 1.3 s: zc %.4f s, acf %.4f s\n", p.zc_period_s, p.acf_period_s);
	assert_true(fabs(p.zc_period_s - 1.3) < 0.01);
	assert_true(fabs(p.acf_period_s - 1.3) < 0.01);
	assert_int_equal(fit_period(z, N, dt, 5, &p, err), 0);
	assert_true(isnan(p.acf_period_s) || p.acf_peak < 0.2); /* white noise: no period */
}

static void test_severity(void **state)
{
	(void)state;
	const double dt = 0.001, T = 0.8;
	const double m = 10, A = 12; /* reverses: min -2 rad/s */
	size_t n = 20000;
	for (size_t i = 0; i < n; i++) {
		t[i] = (double)i * dt;
		x[i] = m + A * sin(2 * M_PI * t[i] / T);
		y[i] = 0.1 + 0.05 * sin(2 * M_PI * t[i] / T + 1);
	}
	struct fit_sev_in in = { .t_s = t, .omega2_rad_s = x, .tob_nm = y, .n = n, .path = "s" };
	struct fit_sev s;
	static double series[20000];
	char err[FIT_ERR_MAX];
	/* 8 s: ten whole periods, so every window's mean is m exactly */
	assert_int_equal(fit_severity(&in, 8.0, &s, series, err), 0);
	print_message("  SSS mean %.4f min %.4f max %.4f over %zu windows, torque %.4f\n",
		      s.sss.mean, s.sss.min, s.sss.max, s.sss.n, s.sss_tob.mean);
	assert_true(fabs(s.sss.min - A / m) < 1e-9 && fabs(s.sss.max - A / m) < 1e-9);
	assert_true(fabs(s.sss_tob.mean - 0.5) < 1e-4); /* its peaks fall between samples */
	assert_in_range(s.sss.n, 11999, 12001);
	assert_true(isnan(series[100]) && isfinite(series[n - 1]));
	/* w2 < 0 for a fraction 1/2 - asin(m/A)/pi of each period */
	double rev = 0.5 - asin(m / A) / M_PI;
	assert_true(fabs(s.reversed_frac - rev) < 0.005);
	assert_true(fabs(s.period.zc_period_s - T) < 0.005);
	assert_true(fabs(s.tob_mean_nm - 0.1) < 1e-3);
	assert_true(fabs(s.tob_cv - 0.05 / sqrt(2) / 0.1) < 0.01);
	/* shorter than one window */
	assert_int_equal(fit_severity(&in, 30.0, &s, NULL, err), -2);
	assert_non_null(strstr(err, "shorter than one 30 s window"));
	/* time going backwards: an input error naming the line */
	static int line[20000];
	for (size_t i = 0; i < n; i++)
		line[i] = (int)i + 2;
	in.line = line;
	t[50] = t[48];
	assert_int_equal(fit_severity(&in, 8.0, &s, NULL, err), -1);
	assert_non_null(strstr(err, "s:52: column t_s"));
}

static void decay_signal(size_t n, double dt, double sigma, double wd, double t_stop,
			 double wob_on_s)
{
	for (size_t i = 0; i < n; i++) {
		t[i] = (double)i * dt;
		double u = t[i] - t_stop;
		x[i] = u < 0 ? 3 : exp(-sigma * u) * (2 * cos(wd * u) - 0.5 * sin(wd * u)) + 0.01;
		y[i] = u < 0 ? 3.14 : 0; /* omega1: stopped at t_stop */
		z[i] = t[i] > wob_on_s ? 5 : 0;
	}
}

static void test_decay(void **state)
{
	(void)state;
	const double kt = 0.1772, j2 = 0.011, c2 = 0.001;
	const double wn = sqrt(kt / j2), zeta = c2 / (2 * sqrt(kt * j2));
	const double sigma = zeta * wn, wd = wn * sqrt(1 - zeta * zeta);
	size_t n = 4000; /* 40 s at 100 Hz */
	decay_signal(n, 0.01, sigma, wd, 2.0, 1e9);
	struct fit_decay_in in = { .t_s = t, .x = x, .omega1_rad_s = y, .wob_n = z, .n = n,
				   .path = "d" };
	struct fit_decay_opts o = FIT_DECAY_DEFAULTS;
	struct fit_decay d;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_decay(&in, &o, &d, err), 0);
	print_message("  logdec: sigma %.6f zeta %.6f wn %.5f; fit: sigma %.6f zeta %.6f wn %.5f "
		      "(truth %.6f %.6f %.5f)\n", d.ld_sigma_per_s, d.ld_zeta, d.ld_wn_rad_s,
		      d.sigma_per_s, d.zeta, d.wn_rad_s, sigma, zeta, wn);
	assert_true(fabs(d.t0_s - 2.2) < 0.011); /* the stop plus the settle time */
	assert_true(fabs(d.ld_sigma_per_s / sigma - 1) < 0.02);
	assert_true(fabs(d.ld_wn_rad_s / wn - 1) < 1e-3);
	assert_true(fabs(d.sigma_per_s / sigma - 1) < 1e-6);
	assert_true(fabs(d.wn_rad_s / wn - 1) < 1e-8);
	assert_true(fabs(d.zeta / zeta - 1) < 1e-6);
	assert_true(fabs(d.offset - 0.01) < 1e-8);
	double c, se;
	fit_decay_c2_from_kt(&d, kt, &c, &se);
	assert_true(fabs(c / c2 - 1) < 1e-6);
	fit_decay_c2_from_j2(&d, j2, &c, &se);
	assert_true(fabs(c / c2 - 1) < 1e-6);
	/* the bit touches the rock during the decay */
	decay_signal(n, 0.01, sigma, wd, 2.0, 30.0);
	assert_int_equal(fit_decay(&in, &o, &d, err), -2);
	assert_non_null(strstr(err, "the bit is on bottom during the decay"));
	/* too short: 1.5 periods */
	decay_signal(n, 0.01, sigma, wd, 2.0, 1e9);
	o.to_s = 4.6;
	assert_int_equal(fit_decay(&in, &o, &d, err), -2);
	assert_non_null(strstr(err, "too short or too damped"));
	/* --from given: the top drive need not be known */
	o = (struct fit_decay_opts)FIT_DECAY_DEFAULTS;
	o.from_s = 10;
	in.omega1_rad_s = NULL;
	assert_int_equal(fit_decay(&in, &o, &d, err), 0);
	assert_true(fabs(d.sigma_per_s / sigma - 1) < 1e-6);
}

int main(void)
{
	gsl_set_error_handler_off();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_period),
		cmocka_unit_test(test_severity),
		cmocka_unit_test(test_decay),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
