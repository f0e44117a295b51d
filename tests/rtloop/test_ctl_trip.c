/*
 * test_ctl_trip.c - the trip sequence through the controller on a test
 * rig: feed stop and back-off until unloaded (or a distance, or a
 * timeout), then the top drive ramped to rest; latched; requests refused
 * while tripped; reset refused during the sequence and while the cause
 * persists, accepted after; a trip at the retract end skips the back-off.
 */
#include <math.h>
#include <string.h>

#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"

static enum ctl_refusal reset(struct ct_rig *r, enum ctl_cause *cause)
{
	struct ctl_request q = { .kind = CTL_REQ_RESET };
	ct_rig_step_req(r, &q, 1);
	if (cause)
		*cause = q.cause;
	return q.result;
}

/* WOB control at 50 N, 100 RPM, settled. */
static void drill(struct ct_rig *r, const struct ctl_params *p)
{
	ct_rig_init(r, p, 1e-4);
	assert_int_equal(ct_rig_mode(r, CTL_MODE_WOB), CTL_OK);
	ct_rig_run(r, 5);
	assert_int_equal(r->out.mode, CTL_MODE_WOB);
	assert_double_equal(r->wob_n, 50, 1);
	assert_double_equal(r->omega1_rad_s, p->control.omega_setpoint_rad_s, 1e-9);
}

static void test_estop_sequence(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p);
	struct ct_rig r;
	drill(&r, &p);
	const double dv = p.control.feed_accel_max_m_s2 * p.control.period_s;
	const double dw = p.safety.stop_ramp_rad_s2 * p.control.period_s;
	double feed0 = r.out.feed_m_s, omega0 = r.out.omega_cmd_rad_s, pos0 = r.pos_m;

	assert_int_equal(ct_rig_request(&r, (struct ctl_request){ .kind = CTL_REQ_ESTOP }), CTL_OK);
	assert_int_equal(r.out.safety, CTL_SAFETY_BACKOFF);
	assert_int_equal(r.out.mode, CTL_MODE_IDLE);
	assert_int_equal(r.out.cause, CTL_CAUSE_ESTOP);
	assert_int_equal(r.out.trips, 1);
	assert_double_equal(r.out.feed_m_s, feed0 - dv, 1e-15);
	assert_double_equal(r.out.omega_cmd_rad_s, omega0, 0);
	const struct ctl_trip_record *rec = ctl_controller_trip(r.c, 0);
	assert_non_null(rec);
	assert_int_equal(rec->cause, CTL_CAUSE_ESTOP);
	assert_int_equal(rec->mode, CTL_MODE_WOB);
	assert_double_equal(rec->wob_n, 50, 1);

	/* back-off: feed toward -backoff_speed, never jumping; rotation held */
	assert_int_equal(reset(&r, NULL), CTL_REFUSED_SEQUENCE);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_WOB), CTL_REFUSED_TRIPPED);
	double prev = r.out.feed_m_s;
	int n = 0;
	while (r.out.safety == CTL_SAFETY_BACKOFF && n++ < 10000) {
		ct_rig_step(&r);
		assert_true(fabs(r.out.feed_m_s - prev) <= dv * (1 + 1e-9));
		assert_true(r.out.feed_m_s >= -p.safety.backoff_speed_m_s - 1e-15);
		if (r.out.safety == CTL_SAFETY_BACKOFF)
			assert_double_equal(r.out.omega_cmd_rad_s, omega0, 0);
		prev = r.out.feed_m_s;
	}
	/* it ended because the bit was unloaded, well before the distance */
	assert_int_equal(r.out.safety, CTL_SAFETY_STOPPING);
	assert_true(r.wob_n <= p.safety.backoff_unload_n + 1e-9);
	assert_true(pos0 - r.pos_m < p.safety.backoff_distance_m);

	/* stop: feed to zero, rotation ramped down, never rising */
	double w = r.out.omega_cmd_rad_s;
	n = 0;
	while (r.out.safety == CTL_SAFETY_STOPPING && n++ < 100000) {
		ct_rig_step(&r);
		assert_true(fabs(r.out.feed_m_s - prev) <= dv * (1 + 1e-9));
		assert_true(r.out.omega_cmd_rad_s <= w);
		assert_true(w - r.out.omega_cmd_rad_s <= dw * (1 + 1e-9));
		prev = r.out.feed_m_s;
		w = r.out.omega_cmd_rad_s;
	}
	assert_int_equal(r.out.safety, CTL_SAFETY_TRIPPED);
	assert_double_equal(r.out.feed_m_s, 0, 0);
	assert_double_equal(r.out.omega_cmd_rad_s, 0, 0);
	/* the ramp took about omega0 / stop_ramp */
	assert_true(n * p.control.period_s >= omega0 / p.safety.stop_ramp_rad_s2 - 0.01);

	/* latched */
	ct_rig_run(&r, 1);
	assert_int_equal(r.out.safety, CTL_SAFETY_TRIPPED);
	assert_int_equal(r.out.cause, CTL_CAUSE_ESTOP);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_OPEN_LOOP), CTL_REFUSED_TRIPPED);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_IDLE), CTL_OK);

	/* e-stop does not persist: reset accepted, then the rig can run again */
	assert_int_equal(reset(&r, NULL), CTL_OK);
	assert_int_equal(r.out.safety, CTL_SAFETY_OK);
	assert_int_equal(r.out.cause, CTL_CAUSE_NONE);
	assert_int_equal(r.out.mode, CTL_MODE_IDLE);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_WOB), CTL_OK);
	ct_rig_free(&r);
}

/* Load cell goes stale in WOB mode: trip; back-off by distance (WOB is not
 * known); reset refused while stale, accepted once fresh. */
static void test_reset_refused_while_cause_persists(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p);
	struct ct_rig r;
	drill(&r, &p);
	double pos0 = r.pos_m;
	r.in.chan[CTL_CHAN_LOADCELL] = CTL_STALE;
	ct_rig_step(&r);
	assert_int_equal(r.out.cause, CTL_CAUSE_STALE_LOADCELL);
	assert_int_equal(r.out.safety, CTL_SAFETY_BACKOFF);
	ct_rig_run(&r, 5);
	assert_int_equal(r.out.safety, CTL_SAFETY_TRIPPED);
	/* retracted the configured distance (to within a step's travel) */
	double back = pos0 - r.pos_m;
	assert_true(back >= p.safety.backoff_distance_m - 2e-6);
	assert_true(back <= p.safety.backoff_distance_m + 2e-5);

	enum ctl_cause cause;
	assert_int_equal(reset(&r, &cause), CTL_REFUSED_PERSISTS);
	assert_int_equal(cause, CTL_CAUSE_STALE_LOADCELL);
	assert_int_equal(r.out.safety, CTL_SAFETY_TRIPPED);
	r.in.chan[CTL_CHAN_LOADCELL] = CTL_FRESH;
	ct_rig_step(&r);
	assert_int_equal(reset(&r, &cause), CTL_OK);
	assert_int_equal(r.out.safety, CTL_SAFETY_OK);
	ct_rig_free(&r);
}

/* Stepper dead: distance integrated from the feed commanded; and a
 * back-off that cannot reach its distance ends at the timeout. */
static void test_backoff_without_position_and_timeout(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p);
	p.safety.backoff_on_unload = false;
	struct ct_rig r;
	drill(&r, &p);
	double pos0 = r.pos_m;
	r.in.chan[CTL_CHAN_STEPPER] = CTL_DEAD;
	ct_rig_step(&r);
	assert_int_equal(r.out.cause, CTL_CAUSE_DEAD_STEPPER);
	while (r.out.safety == CTL_SAFETY_BACKOFF)
		ct_rig_step(&r);
	/* the rig's carriage followed the commands exactly */
	assert_true(pos0 - r.pos_m >= p.safety.backoff_distance_m - 2e-6);
	assert_true(pos0 - r.pos_m <= p.safety.backoff_distance_m + 2e-5);
	ct_rig_free(&r);

	p.safety.backoff_distance_m = 0.5; /* unreachable before the timeout */
	p.safety.backoff_timeout_s = 0.3;
	drill(&r, &p);
	assert_int_equal(ct_rig_request(&r, (struct ctl_request){ .kind = CTL_REQ_ESTOP }), CTL_OK);
	long k0 = r.k;
	while (r.out.safety == CTL_SAFETY_BACKOFF)
		ct_rig_step(&r);
	double took = (double)(r.k - k0) * p.control.period_s;
	assert_double_equal(took, 0.3, 0.0015);
	ct_rig_free(&r);
}

/* Retracting into the upper switch: trip, no back-off (already at the
 * retract end), straight to the rotation stop; at rest it can be reset
 * with the switch still pressed, and only feeding down is allowed. */
static void test_upper_limit_skips_backoff(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p);
	p.safety.backoff_on_unload = false; /* off bottom: the switch alone must end it */
	struct ct_rig r;
	ct_rig_init(&r, &p, 0.01);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_OPEN_LOOP), CTL_OK);
	assert_int_equal(ct_rig_request(&r, (struct ctl_request){ .kind = CTL_REQ_FEED,
								   .value = -1e-3 }),
			 CTL_OK);
	ct_rig_run(&r, 1);
	r.in.limit_upper = true;
	ct_rig_step(&r);
	assert_int_equal(r.out.cause, CTL_CAUSE_LIMIT_UPPER);
	assert_int_equal(r.out.safety, CTL_SAFETY_STOPPING);
	assert_true(r.out.feed_m_s > -1e-3); /* slowing, not retracting further */
	ct_rig_run(&r, 3);
	assert_int_equal(r.out.safety, CTL_SAFETY_TRIPPED);
	assert_int_equal(reset(&r, NULL), CTL_OK);
	assert_int_equal(ct_rig_mode(&r, CTL_MODE_OPEN_LOOP), CTL_OK);
	assert_int_equal(ct_rig_request(&r, (struct ctl_request){ .kind = CTL_REQ_FEED,
								   .value = -1e-4 }),
			 CTL_REFUSED_AT_LIMIT);
	assert_int_equal(ct_rig_request(&r, (struct ctl_request){ .kind = CTL_REQ_FEED,
								   .value = 1e-4 }),
			 CTL_OK);
	ct_rig_free(&r);
}

/* A WOB overload trips the supervisor through the controller. */
static void test_overload_trips(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p);
	struct ct_rig r;
	drill(&r, &p);
	r.frozen_wob = true;
	r.wob_frozen_n = p.safety.wob_trip_max_n + 1;
	ct_rig_step(&r);
	assert_int_equal(r.out.cause, CTL_CAUSE_WOB);
	assert_true(r.out.conditions & CTL_CAUSE_BIT(CTL_CAUSE_WOB));
	assert_int_equal(ctl_controller_trip(r.c, 0)->cause, CTL_CAUSE_WOB);
	assert_double_equal(ctl_controller_trip(r.c, 0)->wob_n, r.wob_frozen_n, 0);
	ct_rig_free(&r);
}

/* A cycle that comes stall_trip_s late (rtloop stopped or hung while the
 * drivers stopped the rig on their own) trips outside idle, once; a shorter
 * hiccup does not; in idle a stall commands nothing and trips nothing. */
static void test_stall_trips_outside_idle(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p);
	assert_double_equal(p.safety.stall_trip_s, 0.05, 0);
	struct ct_rig r;
	drill(&r, &p);
	const long per_stall = llround(p.safety.stall_trip_s / p.control.period_s);
	r.k += per_stall - 2; /* a cycle one period short of the limit */
	ct_rig_step(&r);
	assert_int_equal(r.out.safety, CTL_SAFETY_OK);
	assert_int_equal(r.out.mode, CTL_MODE_WOB);
	r.k += per_stall; /* and one at it */
	ct_rig_step(&r);
	assert_int_not_equal(r.out.safety, CTL_SAFETY_OK);
	assert_int_equal(r.out.cause, CTL_CAUSE_STALL);
	assert_string_equal(ctl_cause_name(CTL_CAUSE_STALL), "control-stall");
	/* the condition lasts one cycle: reset once the sequence is done */
	ct_rig_run(&r, 10);
	assert_int_equal(r.out.safety, CTL_SAFETY_TRIPPED);
	assert_false(r.out.conditions & CTL_CAUSE_BIT(CTL_CAUSE_STALL));
	assert_int_equal(ct_rig_request(&r, (struct ctl_request){ .kind = CTL_REQ_RESET }), CTL_OK);
	assert_int_equal(r.out.safety, CTL_SAFETY_OK);
	/* idle now: a stall is reported as a condition only */
	r.k += 10 * per_stall;
	ct_rig_step(&r);
	assert_int_equal(r.out.safety, CTL_SAFETY_OK);
	assert_true(r.out.conditions & CTL_CAUSE_BIT(CTL_CAUSE_STALL));
	ct_rig_free(&r);
	/* 0 turns it off */
	p.safety.stall_trip_s = 0;
	drill(&r, &p);
	r.k += 1000;
	ct_rig_step(&r);
	assert_int_equal(r.out.safety, CTL_SAFETY_OK);
	ct_rig_free(&r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_estop_sequence),
		cmocka_unit_test(test_reset_refused_while_cause_persists),
		cmocka_unit_test(test_backoff_without_position_and_timeout),
		cmocka_unit_test(test_upper_limit_skips_backoff),
		cmocka_unit_test(test_overload_trips),
		cmocka_unit_test(test_stall_trips_outside_idle),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
