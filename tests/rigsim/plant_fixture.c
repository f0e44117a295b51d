/*
 * plant_fixture.c - see plant_fixture.h.
 */
#include <math.h>
#include <stdlib.h>
#include <time.h>

#include "tests/rigsim/plant_fixture.h"
#include "tests/testutil.h"

void pf_params(struct plant_params *p)
{
	char err[CFG_ERR_MAX];
	int rc = plant_params_defaults(p, err);
	if (rc)
		print_error("defaults: %s\n", err);
	assert_int_equal(rc, 0);
	p->sensors.noise = false;
	p->axial.mode = PLANT_AXIAL_FORCE;
}

void pf_init(struct plant *pl, const struct plant_params *p)
{
	char err[PLANT_ERR_MAX];
	int rc = plant_init(pl, p, err);
	if (rc)
		print_error("plant_init: %s\n", err);
	assert_int_equal(rc, 0);
}

double pf_law_nm(double mu, double a, double b, double rpm0, double f_n, double rpm)
{
	if (f_n <= 0.0 || rpm == 0.0)
		return 0.0;
	const double x = fabs(rpm);
	const double t = mu * pow(f_n, a) * pow(x, b) * (1.0 - exp(-x / rpm0));
	return rpm > 0.0 ? t : -t;
}

void pf_find_peaks(const double *x, size_t n, double t0_s, double dt_s, struct pf_peaks *pk)
{
	pk->n = 0;
	pk->t_s = calloc(n / 2 + 1, sizeof(double));
	pk->v = calloc(n / 2 + 1, sizeof(double));
	assert_non_null(pk->t_s);
	assert_non_null(pk->v);
	for (size_t i = 1; i + 1 < n; i++) {
		if (!(x[i] > x[i - 1] && x[i] >= x[i + 1]))
			continue;
		/* parabola through the three samples */
		const double d = x[i - 1] - 2.0 * x[i] + x[i + 1];
		const double off = d != 0.0 ? 0.5 * (x[i - 1] - x[i + 1]) / d : 0.0;
		pk->t_s[pk->n] = t0_s + ((double)i + off) * dt_s;
		pk->v[pk->n] = x[i] - 0.25 * (x[i - 1] - x[i + 1]) * off;
		pk->n++;
	}
}

void pf_free_peaks(struct pf_peaks *pk)
{
	free(pk->t_s);
	free(pk->v);
	pk->t_s = pk->v = NULL;
	pk->n = 0;
}

double pf_log_slope(const struct pf_peaks *pk)
{
	double st = 0, sy = 0, stt = 0, sty = 0;
	size_t m = 0;
	for (size_t i = 0; i < pk->n; i++) {
		if (!(pk->v[i] > 0.0))
			continue;
		const double t = pk->t_s[i], y = log(pk->v[i]);
		st += t;
		sy += y;
		stt += t * t;
		sty += t * y;
		m++;
	}
	assert_true(m >= 3);
	const double dm = (double)m;
	return (dm * sty - st * sy) / (dm * stt - st * st);
}

int pf_limit_cycle(const double *w, size_t n, double t0_s, double dt_s, double level,
		   struct pf_cycle *c)
{
	/* upward crossings of level, interpolated */
	size_t first_i = 0, last_i = 0;
	double first_t = 0, last_t = 0;
	int ncross = 0;
	for (size_t i = 1; i < n; i++) {
		if (w[i - 1] < level && w[i] >= level) {
			const double frac = (level - w[i - 1]) / (w[i] - w[i - 1]);
			const double t = t0_s + ((double)(i - 1) + frac) * dt_s;
			if (!ncross) {
				first_t = t;
				first_i = i;
			}
			last_t = t;
			last_i = i;
			ncross++;
		}
	}
	if (ncross < 2)
		return -1;
	c->ncycles = ncross - 1;
	c->period_s = (last_t - first_t) / c->ncycles;
	/* whole cycles: samples [first_i, last_i), trapezoid mean */
	double sum = 0, mx = -INFINITY, mn = INFINITY;
	for (size_t i = first_i; i < last_i; i++) {
		sum += 0.5 * (w[i] + w[i + 1]);
		mx = fmax(mx, w[i]);
		mn = fmin(mn, w[i]);
	}
	c->mean_rad_s = sum / (double)(last_i - first_i);
	c->max_rad_s = mx;
	c->min_rad_s = mn;
	c->sss = (mx - mn) / (2.0 * c->mean_rad_s);
	return 0;
}

double pf_sss_window(const double *w, size_t i0, size_t i1)
{
	double sum = 0, mx = -INFINITY, mn = INFINITY;
	for (size_t i = i0; i < i1; i++) {
		sum += w[i];
		mx = fmax(mx, w[i]);
		mn = fmin(mn, w[i]);
	}
	return (mx - mn) / (2.0 * sum / (double)(i1 - i0));
}

double pf_cpu_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
