/*
 * ctl_testlib.c - see ctl_testlib.h. Invariant: deterministic (no clock, no
 * randomness): the same calls give the same trajectory.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"

void ct_assert_near(double got, double want, double tol, const char *expr, const char *file,
		    int line)
{
	if (got == want || fabs(got - want) <= tol)
		return;
	print_error("%s = %.17g, expected %.17g within %g\n", expr, got, want, tol);
	_fail(file, line);
}

void ct_params_default(struct ctl_params *p)
{
	char err[CFG_ERR_MAX];
	memset(p, 0, sizeof *p);
	struct cfg_schema s = ctl_params_schema(p);
	int rc = cfg_defaults(&s, 1, err);
	if (rc != 0)
		fprintf(stderr, "cfg_defaults: %s\n", err);
	assert_int_equal(rc, 0);
	const char *why = ctl_params_check(p);
	if (why)
		fprintf(stderr, "ctl_params_check: %s\n", why);
	assert_null(why);
}

void ct_rig_init(struct ct_rig *r, const struct ctl_params *p, double rock_gap_m)
{
	memset(r, 0, sizeof *r);
	r->p = *p;
	const char *why = NULL;
	r->c = ctl_controller_new(p, &why);
	if (!r->c)
		fprintf(stderr, "ctl_controller_new: %s\n", why);
	assert_non_null(r->c);
	r->t0_ns = 1000000000; /* an arbitrary non-zero clock origin */
	r->pos_m = 0.01;
	r->rock_m = r->pos_m + rock_gap_m;
	r->k_ax_n_m = 1e6;
	r->depth_per_rev_per_n = 0.05e-3 / 50; /* 0.05 mm/rev at 50 N */
	r->tob_per_n = 0.0015;
	r->sensor_div = 10; /* 100 Hz at 1 ms */
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		r->in.chan[ch] = CTL_FRESH;
}

void ct_rig_free(struct ct_rig *r)
{
	ctl_controller_free(r->c);
	r->c = NULL;
}

double ct_rig_time_s(const struct ct_rig *r)
{
	return (double)r->k * r->p.control.period_s;
}

static void plant_outputs(struct ct_rig *r)
{
	double pen = r->pos_m - r->rock_m;
	r->wob_n = r->frozen_wob ? r->wob_frozen_n : (pen > 0 ? r->k_ax_n_m * pen : 0);
	r->tob_nm = r->tob_per_n * r->wob_n;
	if (r->k % r->sensor_div == 0) {
		r->count++;
		if (r->downhole) {
			r->downhole(r, ct_rig_time_s(r), &r->omega2_rad_s, &r->domega2_rad_s2);
		} else {
			r->omega2_rad_s = r->omega1_rad_s;
			r->domega2_rad_s2 = 0;
		}
	}
	struct ctl_inputs *in = &r->in;
	in->t_ns = r->t0_ns + (int64_t)llround((double)r->k * r->p.control.period_s * 1e9);
	in->omega1_rad_s = r->omega1_rad_s;
	in->omega2_rad_s = r->omega2_rad_s;
	in->domega2_rad_s2 = r->domega2_rad_s2;
	in->omega2_count = r->count;
	in->wob_n = r->wob_n;
	in->tob_nm = r->tob_nm;
	in->pos_m = r->pos_m;
}

static void plant_advance(struct ct_rig *r)
{
	double dt = r->p.control.period_s;
	if (r->servo_tau_s > 0)
		r->omega1_rad_s += (r->out.omega_cmd_rad_s - r->omega1_rad_s) * dt / r->servo_tau_s;
	else
		r->omega1_rad_s = r->out.omega_cmd_rad_s;
	r->pos_m += r->out.feed_m_s * dt;
	if (r->wob_n > 0)
		r->rock_m += r->depth_per_rev_per_n * r->wob_n * r->omega1_rad_s / (2 * M_PI) * dt;
}

void ct_rig_step_req(struct ct_rig *r, struct ctl_request *req, size_t n)
{
	plant_outputs(r);
	r->in.requests = req;
	r->in.n_requests = n;
	ctl_controller_step(r->c, &r->in, &r->out);
	r->in.requests = NULL;
	r->in.n_requests = 0;
	plant_advance(r);
	r->k++;
}

void ct_rig_step(struct ct_rig *r)
{
	ct_rig_step_req(r, NULL, 0);
}

void ct_rig_run(struct ct_rig *r, double seconds)
{
	long n = lround(seconds / r->p.control.period_s);
	for (long i = 0; i < n; i++)
		ct_rig_step(r);
}

enum ctl_refusal ct_rig_request(struct ct_rig *r, struct ctl_request req)
{
	ct_rig_step_req(r, &req, 1);
	assert_non_null(req.reason);
	return req.result;
}

enum ctl_refusal ct_rig_mode(struct ct_rig *r, enum ctl_mode m)
{
	return ct_rig_request(r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = m });
}
