/*
 * test_ctl_supervisor.c - the supervisor's logic: every trip cause from a
 * nominal state (table-driven: the cause alone, recorded with its values;
 * the WOB cause from both sides of its band), the WOB band's edges and the
 * load cell it is judged on,
 * the mode gate (which losses trip where), directional limits, priority of
 * simultaneous causes, reset refusals, end-stop contact counting with
 * hysteresis, and the trip log ring.
 */
#include <math.h>
#include <string.h>

#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"
#include "rtloop/ctl_supervisor.h"

static struct ctl_params P;

static int setup(void **state)
{
	(void)state;
	ct_params_default(&P);
	return 0;
}

/* Drilling at 50 N, 100 RPM, mid-travel, everything fresh: no condition. */
static struct ctl_sup_in nominal(void)
{
	return (struct ctl_sup_in){
		.t_ns = 123456789,
		.mode = CTL_MODE_WOB,
		.chan = { CTL_FRESH, CTL_FRESH, CTL_FRESH, CTL_FRESH },
		.wob_n = 50,
		.tob_nm = 0.08,
		.omega1_rad_s = 10.47,
		.omega2_rad_s = 9.5,
		.pos_m = 0.05,
		.feed_m_s = 1e-4,
		.omega_cmd_rad_s = 10.47,
		.windup_rad = 0.45,
	};
}

struct cause_case {
	enum ctl_cause cause;
	void (*apply)(struct ctl_sup_in *in, struct ctl_params *p);
};

static void c_estop(struct ctl_sup_in *in, struct ctl_params *p)
{
	(void)p;
	in->estop = true;
}
static void c_lower(struct ctl_sup_in *in, struct ctl_params *p)
{
	(void)p;
	in->limit_lower = true; /* feeding down into it */
}
static void c_upper(struct ctl_sup_in *in, struct ctl_params *p)
{
	(void)p;
	in->limit_upper = true;
	in->feed_m_s = -1e-3; /* retracting into it */
}
static void c_travel(struct ctl_sup_in *in, struct ctl_params *p)
{
	in->pos_m = p->safety.pos_max_m + 1e-4;
}
static void c_wob_hi(struct ctl_sup_in *in, struct ctl_params *p)
{
	in->wob_n = p->safety.wob_trip_max_n + 0.1;
}
static void c_wob_lo(struct ctl_sup_in *in, struct ctl_params *p)
{
	in->wob_n = p->safety.wob_trip_min_n - 0.1; /* tension: pulling on the rock */
}
static void c_tob(struct ctl_sup_in *in, struct ctl_params *p)
{
	in->tob_nm = -(p->safety.tob_trip_max_nm + 0.01); /* |TOB| */
}
static void c_speed(struct ctl_sup_in *in, struct ctl_params *p)
{
	in->omega1_rad_s = p->safety.omega1_trip_max_rad_s + 0.5;
}
static void c_windup(struct ctl_sup_in *in, struct ctl_params *p)
{
	p->safety.windup_trip = true;
	in->windup_rad = -p->safety.end_stop_rad; /* either direction */
}
#define CHAN_CASE(name, ch, state)                                                           \
	static void name(struct ctl_sup_in *in, struct ctl_params *p)                        \
	{                                                                                    \
		(void)p;                                                                     \
		in->chan[ch] = state;                                                        \
		if (ch == CTL_CHAN_XBEE)                                                     \
			in->mode = CTL_MODE_FEEDBACK; /* where xbee loss trips */            \
	}
CHAN_CASE(c_dead_xbee, CTL_CHAN_XBEE, CTL_DEAD)
CHAN_CASE(c_dead_servo, CTL_CHAN_SERVO, CTL_DEAD)
CHAN_CASE(c_dead_load, CTL_CHAN_LOADCELL, CTL_DEAD)
CHAN_CASE(c_dead_step, CTL_CHAN_STEPPER, CTL_DEAD)
CHAN_CASE(c_stale_xbee, CTL_CHAN_XBEE, CTL_STALE)
CHAN_CASE(c_stale_servo, CTL_CHAN_SERVO, CTL_STALE)
CHAN_CASE(c_stale_load, CTL_CHAN_LOADCELL, CTL_STALE)
CHAN_CASE(c_stale_step, CTL_CHAN_STEPPER, CTL_STALE)
static void c_stall(struct ctl_sup_in *in, struct ctl_params *p)
{
	(void)p;
	in->stalled = true;
}

static const struct cause_case cases[] = {
	{ CTL_CAUSE_ESTOP, c_estop },
	{ CTL_CAUSE_LIMIT_LOWER, c_lower },
	{ CTL_CAUSE_LIMIT_UPPER, c_upper },
	{ CTL_CAUSE_TRAVEL, c_travel },
	{ CTL_CAUSE_WOB, c_wob_hi },
	{ CTL_CAUSE_WOB, c_wob_lo },
	{ CTL_CAUSE_TOB, c_tob },
	{ CTL_CAUSE_TOP_SPEED, c_speed },
	{ CTL_CAUSE_WINDUP, c_windup },
	{ CTL_CAUSE_DEAD_XBEE, c_dead_xbee },
	{ CTL_CAUSE_DEAD_SERVO, c_dead_servo },
	{ CTL_CAUSE_DEAD_LOADCELL, c_dead_load },
	{ CTL_CAUSE_DEAD_STEPPER, c_dead_step },
	{ CTL_CAUSE_STALE_XBEE, c_stale_xbee },
	{ CTL_CAUSE_STALE_SERVO, c_stale_servo },
	{ CTL_CAUSE_STALE_LOADCELL, c_stale_load },
	{ CTL_CAUSE_STALE_STEPPER, c_stale_step },
	{ CTL_CAUSE_STALL, c_stall },
};

/* Every cause: alone it trips, it is the recorded cause, the record holds
 * the cycle's values, it has a name and a sentence. WOB has two cases, above
 * its maximum and below its minimum. */
static void test_every_cause_trips(void **state)
{
	(void)state;
	/* the table covers every cause but NONE, each once, WOB twice */
	for (int c = CTL_CAUSE_NONE + 1; c < CTL_CAUSE_COUNT; c++) {
		int n = 0;
		for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
			n += cases[i].cause == (enum ctl_cause)c;
		if (n != (c == CTL_CAUSE_WOB ? 2 : 1))
			print_error("cause %s has %d cases\n", ctl_cause_name((enum ctl_cause)c), n);
		assert_int_equal(n, c == CTL_CAUSE_WOB ? 2 : 1);
	}
	assert_int_equal(sizeof cases / sizeof cases[0], CTL_CAUSE_COUNT);
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct ctl_params p = P;
		struct ctl_sup_in in = nominal();
		struct ctl_supervisor s;
		ctl_supervisor_init(&s);
		uint32_t alarms = 0;
		/* nominal: nothing */
		assert_false(ctl_supervisor_step(&s, &p.safety, &in, &alarms));
		assert_int_equal(s.raw, 0);
		cases[i].apply(&in, &p);
		in.t_ns += 1000000;
		bool tripped = ctl_supervisor_step(&s, &p.safety, &in, &alarms);
		if (!tripped)
			print_error("cause %s did not trip\n", ctl_cause_name(cases[i].cause));
		assert_true(tripped);
		assert_true(s.latched);
		assert_int_equal(s.cause, cases[i].cause);
		assert_int_equal(s.gated, CTL_CAUSE_BIT(cases[i].cause));
		const struct ctl_trip_record *r = ctl_supervisor_trip(&s, 0);
		assert_non_null(r);
		assert_int_equal(r->cause, cases[i].cause);
		assert_int_equal(r->t_ns, in.t_ns);
		assert_int_equal(r->mode, in.mode);
		assert_double_equal(r->wob_n, in.wob_n, 0);
		assert_double_equal(r->tob_nm, in.tob_nm, 0);
		assert_double_equal(r->omega1_rad_s, in.omega1_rad_s, 0);
		assert_double_equal(r->pos_m, in.pos_m, 0);
		assert_double_equal(r->windup_rad, in.windup_rad, 0);
		assert_memory_equal(r->chan, in.chan, sizeof in.chan);
		assert_string_not_equal(ctl_cause_name(cases[i].cause), "?");
		assert_true(strlen(ctl_cause_text(cases[i].cause)) > 10);
		/* latched: the same condition again does not record a second trip */
		assert_false(ctl_supervisor_step(&s, &p.safety, &in, &alarms));
		assert_int_equal(s.ntrips, 1);
	}
}

/* The WOB band [wob_trip_min_n, wob_trip_max_n] is closed: its edges do not
 * trip, the next double outside either edge trips as CTL_CAUSE_WOB in every
 * mode (a value cause, gated nowhere); a load cell that is not fresh cannot
 * judge it (ctl_supervisor_conditions): no WOB condition however far out,
 * only the channel's own loss. */
static void test_wob_band_both_sides(void **state)
{
	(void)state;
	const double lo = P.safety.wob_trip_min_n, hi = P.safety.wob_trip_max_n;
	assert_true(lo < 0.0 && hi > 0.0);
	const struct {
		double wob_n;
		bool trips;
	} t[] = {
		{ lo, false },
		{ nextafter(lo, -INFINITY), true },
		{ lo - 1000.0, true },
		{ hi, false },
		{ nextafter(hi, INFINITY), true },
	};
	for (int m = 0; m < CTL_MODE_COUNT; m++) {
		for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
			struct ctl_sup_in in = nominal();
			in.mode = (enum ctl_mode)m;
			in.wob_n = t[i].wob_n;
			struct ctl_supervisor s;
			ctl_supervisor_init(&s);
			uint32_t alarms = 0;
			const bool tripped = ctl_supervisor_step(&s, &P.safety, &in, &alarms);
			if (tripped != t[i].trips)
				print_error("mode %d, WOB %.17g N: tripped %d, want %d\n", m,
					    t[i].wob_n, tripped, t[i].trips);
			assert_int_equal(tripped, t[i].trips);
			assert_int_equal(s.raw, t[i].trips ? CTL_CAUSE_BIT(CTL_CAUSE_WOB) : 0);
			if (t[i].trips)
				assert_int_equal(s.cause, CTL_CAUSE_WOB);
		}
		const enum ctl_fresh lost[] = { CTL_STALE, CTL_DEAD };
		for (size_t j = 0; j < 2; j++) {
			struct ctl_sup_in in = nominal();
			in.mode = (enum ctl_mode)m;
			in.wob_n = lo - 1000.0;
			in.chan[CTL_CHAN_LOADCELL] = lost[j];
			const enum ctl_cause own = lost[j] == CTL_DEAD
							   ? ctl_cause_dead(CTL_CHAN_LOADCELL)
							   : ctl_cause_stale(CTL_CHAN_LOADCELL);
			assert_int_equal(ctl_supervisor_conditions(&P.safety, &in, false),
					 CTL_CAUSE_BIT(own));
		}
	}
}

/* Losses trip by mode: servo/load cell/stepper in every mode but idle, the
 * down-hole sensor only as safety.xbee_loss says; in idle, alarms only. */
static void test_gate_by_mode(void **state)
{
	(void)state;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		for (int m = 0; m < CTL_MODE_COUNT; m++) {
			for (int pol = 0; pol < 3; pol++) {
				struct ctl_params p = P;
				p.safety.xbee_loss = pol;
				struct ctl_sup_in in = nominal();
				in.mode = (enum ctl_mode)m;
				in.chan[ch] = CTL_STALE;
				struct ctl_supervisor s;
				ctl_supervisor_init(&s);
				uint32_t alarms = 0;
				bool tripped = ctl_supervisor_step(&s, &p.safety, &in, &alarms);
				bool want;
				if (ch != CTL_CHAN_XBEE)
					want = m != CTL_MODE_IDLE;
				else if (pol == CTL_XBEE_LOSS_TRIP_FEEDBACK)
					want = m == CTL_MODE_FEEDBACK;
				else if (pol == CTL_XBEE_LOSS_TRIP_ACTIVE)
					want = m != CTL_MODE_IDLE;
				else
					want = false;
				assert_int_equal(tripped, want);
				assert_true(alarms & CTL_ALARM_NOTFRESH(ch));
				assert_true(s.raw & CTL_CAUSE_BIT(ctl_cause_stale((enum ctl_chan)ch)));
			}
		}
	}
}

/* Switches and travel limits count only while the feed heads into them. */
static void test_limits_are_directional(void **state)
{
	(void)state;
	static const struct {
		bool lower, upper;
		double pos, feed;
		uint32_t want;
	} t[] = {
		{ true, false, 0.05, 0, 0 },
		{ true, false, 0.05, -1e-3, 0 },
		{ true, false, 0.05, 1e-6, CTL_CAUSE_BIT(CTL_CAUSE_LIMIT_LOWER) },
		{ false, true, 0.05, 0, 0 },
		{ false, true, 0.05, 1e-3, 0 },
		{ false, true, 0.05, -1e-6, CTL_CAUSE_BIT(CTL_CAUSE_LIMIT_UPPER) },
		{ false, false, 0.2, 0, 0 },
		{ false, false, 0.2, -1e-3, 0 },
		{ false, false, 0.2, 1e-3, CTL_CAUSE_BIT(CTL_CAUSE_TRAVEL) },
		{ false, false, -0.01, 1e-3, 0 },
		{ false, false, -0.01, -1e-3, CTL_CAUSE_BIT(CTL_CAUSE_TRAVEL) },
	};
	for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
		struct ctl_sup_in in = nominal();
		in.limit_lower = t[i].lower;
		in.limit_upper = t[i].upper;
		in.pos_m = t[i].pos;
		in.feed_m_s = t[i].feed;
		assert_int_equal(ctl_supervisor_conditions(&P.safety, &in, false), t[i].want);
		/* and a stale stepper's switches are not judged */
		in.chan[CTL_CHAN_STEPPER] = CTL_STALE;
		assert_int_equal(ctl_supervisor_conditions(&P.safety, &in, false) &
					 ~CTL_CAUSE_BIT(CTL_CAUSE_STALE_STEPPER),
				 0);
	}
}

/* Simultaneous causes: the highest priority is recorded, all are kept. */
static void test_priority(void **state)
{
	(void)state;
	struct ctl_sup_in in = nominal();
	in.wob_n = 1000;
	in.chan[CTL_CHAN_SERVO] = CTL_DEAD;
	in.estop = true;
	struct ctl_supervisor s;
	ctl_supervisor_init(&s);
	uint32_t alarms = 0;
	assert_true(ctl_supervisor_step(&s, &P.safety, &in, &alarms));
	assert_int_equal(s.cause, CTL_CAUSE_ESTOP);
	uint32_t all = CTL_CAUSE_BIT(CTL_CAUSE_ESTOP) | CTL_CAUSE_BIT(CTL_CAUSE_WOB) |
		       CTL_CAUSE_BIT(CTL_CAUSE_DEAD_SERVO);
	assert_int_equal(ctl_supervisor_trip(&s, 0)->conditions, all);
	assert_int_equal(ctl_supervisor_first(all & ~CTL_CAUSE_BIT(CTL_CAUSE_ESTOP)),
			 CTL_CAUSE_WOB);
	assert_int_equal(ctl_supervisor_first(0), CTL_CAUSE_NONE);
}

/* Reset: refused while the sequence runs, while the cause persists, while
 * another idle-tripping condition is present; accepted after. */
static void test_reset_rules(void **state)
{
	(void)state;
	struct ctl_supervisor s;
	ctl_supervisor_init(&s);
	enum ctl_cause pers;
	const char *why;
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why), CTL_OK);

	struct ctl_sup_in in = nominal();
	in.chan[CTL_CHAN_LOADCELL] = CTL_STALE;
	uint32_t alarms = 0;
	assert_true(ctl_supervisor_step(&s, &P.safety, &in, &alarms));
	assert_int_equal(s.cause, CTL_CAUSE_STALE_LOADCELL);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, false, &pers, &why),
			 CTL_REFUSED_SEQUENCE);
	/* in idle the loss no longer trips, but it is the latched cause: persists */
	in.mode = CTL_MODE_IDLE;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why),
			 CTL_REFUSED_PERSISTS);
	assert_int_equal(pers, CTL_CAUSE_STALE_LOADCELL);
	assert_string_equal(why, ctl_cause_text(CTL_CAUSE_STALE_LOADCELL));
	assert_true(s.latched);
	/* cause gone, but the WOB is now over its limit: would re-trip in idle */
	in.chan[CTL_CHAN_LOADCELL] = CTL_FRESH;
	in.wob_n = 500;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why),
			 CTL_REFUSED_PERSISTS);
	assert_int_equal(pers, CTL_CAUSE_WOB);
	/* a stale servo does not trip in idle: no obstacle to the reset */
	in.wob_n = 50;
	in.chan[CTL_CHAN_SERVO] = CTL_STALE;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why), CTL_OK);
	assert_false(s.latched);
	assert_int_equal(s.cause, CTL_CAUSE_NONE);
}

/* A cause is only gone when it is known to be: a lost channel that went
 * from stale to dead is still lost, and a value (WOB, TOB, top speed)
 * judged on a channel that is not fresh cannot be judged gone. */
static void test_reset_needs_the_cause_known_gone(void **state)
{
	(void)state;
	struct ctl_supervisor s;
	ctl_supervisor_init(&s);
	enum ctl_cause pers;
	const char *why;
	uint32_t alarms = 0;
	struct ctl_sup_in in = nominal();
	in.chan[CTL_CHAN_LOADCELL] = CTL_STALE;
	assert_true(ctl_supervisor_step(&s, &P.safety, &in, &alarms));
	assert_int_equal(s.cause, CTL_CAUSE_STALE_LOADCELL);
	in.mode = CTL_MODE_IDLE;
	in.chan[CTL_CHAN_LOADCELL] = CTL_DEAD; /* worse, not back */
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why),
			 CTL_REFUSED_PERSISTS);
	assert_int_equal(pers, CTL_CAUSE_DEAD_LOADCELL);
	in.chan[CTL_CHAN_LOADCELL] = CTL_FRESH;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why), CTL_OK);

	/* over-WOB trip, then the load cell goes stale: the WOB is unknown */
	in = nominal();
	in.wob_n = 500;
	assert_true(ctl_supervisor_step(&s, &P.safety, &in, &alarms));
	assert_int_equal(s.cause, CTL_CAUSE_WOB);
	in.mode = CTL_MODE_IDLE;
	in.chan[CTL_CHAN_LOADCELL] = CTL_STALE;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why),
			 CTL_REFUSED_PERSISTS);
	assert_int_equal(pers, CTL_CAUSE_STALE_LOADCELL);
	in.chan[CTL_CHAN_LOADCELL] = CTL_FRESH;
	in.wob_n = 50;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why), CTL_OK);

	/* over-speed trip, servo then dead: refused until it is back */
	in = nominal();
	in.omega1_rad_s = 1e3;
	assert_true(ctl_supervisor_step(&s, &P.safety, &in, &alarms));
	assert_int_equal(s.cause, CTL_CAUSE_TOP_SPEED);
	in.mode = CTL_MODE_IDLE;
	in.chan[CTL_CHAN_SERVO] = CTL_DEAD;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why),
			 CTL_REFUSED_PERSISTS);
	assert_int_equal(pers, CTL_CAUSE_DEAD_SERVO);
	in.chan[CTL_CHAN_SERVO] = CTL_FRESH;
	in.omega1_rad_s = 0;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why), CTL_OK);

	/* a lost channel the cause does not depend on is no obstacle: WOB trip,
	 * the down-hole sensor dead (it does not trip in idle) */
	in = nominal();
	in.wob_n = 500;
	assert_true(ctl_supervisor_step(&s, &P.safety, &in, &alarms));
	in.mode = CTL_MODE_IDLE;
	in.wob_n = 50;
	in.chan[CTL_CHAN_XBEE] = CTL_DEAD;
	ctl_supervisor_step(&s, &P.safety, &in, &alarms);
	assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why), CTL_OK);
}

/* End stop: contacts counted on entering, hysteresis against chatter;
 * alarm while in contact; no trip unless windup_trip. */
static void test_windup_contacts_counted(void **state)
{
	(void)state;
	struct ctl_params p = P;
	double on = p.safety.end_stop_rad - p.safety.windup_margin_rad;
	double off = on - p.safety.windup_release_rad;
	/* chatter around the contact level counts once; a release and a new
	 * approach (either sign) counts again */
	static const double path[] = { 0, 1, 2.0, 2.05, 2.04, 2.06, 2.01, 2.05, 1.9, 1.0,
				       -2.1, -2.0, -1.5, 2.09, 2.0 };
	static const uint32_t want_contacts[] = { 0, 0, 0, 1, 1, 1, 1, 1, 1, 1,
						  2, 2, 2, 3, 3 };
	assert_true(2.01 > off && 2.04 < on && 1.9 < off);
	struct ctl_supervisor s;
	ctl_supervisor_init(&s);
	for (size_t i = 0; i < sizeof path / sizeof path[0]; i++) {
		struct ctl_sup_in in = nominal();
		in.windup_rad = path[i];
		uint32_t alarms = 0;
		assert_false(ctl_supervisor_step(&s, &p.safety, &in, &alarms));
		assert_int_equal(s.contacts, want_contacts[i]);
		assert_int_equal(!!(alarms & CTL_ALARM_WINDUP_CONTACT), s.contact);
	}
}

/* The log keeps the last CTL_TRIP_LOG trips, numbered from 0. */
static void test_trip_log_ring(void **state)
{
	(void)state;
	struct ctl_supervisor s;
	ctl_supervisor_init(&s);
	enum ctl_cause pers;
	const char *why;
	for (uint32_t i = 0; i < CTL_TRIP_LOG + 5; i++) {
		struct ctl_sup_in in = nominal();
		in.estop = true;
		in.t_ns = 1000 + i;
		uint32_t alarms = 0;
		assert_true(ctl_supervisor_step(&s, &P.safety, &in, &alarms));
		in.estop = false;
		ctl_supervisor_step(&s, &P.safety, &in, &alarms);
		assert_int_equal(ctl_supervisor_reset(&s, &P.safety, true, &pers, &why), CTL_OK);
	}
	assert_int_equal(s.ntrips, CTL_TRIP_LOG + 5);
	for (uint32_t i = 0; i < 5; i++)
		assert_null(ctl_supervisor_trip(&s, i));
	for (uint32_t i = 5; i < CTL_TRIP_LOG + 5; i++) {
		const struct ctl_trip_record *r = ctl_supervisor_trip(&s, i);
		assert_non_null(r);
		assert_int_equal(r->seq, i);
		assert_int_equal(r->t_ns, 1000 + i);
	}
	assert_null(ctl_supervisor_trip(&s, CTL_TRIP_LOG + 5));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_cause_trips),
		cmocka_unit_test(test_wob_band_both_sides),
		cmocka_unit_test(test_gate_by_mode),
		cmocka_unit_test(test_limits_are_directional),
		cmocka_unit_test(test_priority),
		cmocka_unit_test(test_reset_rules),
		cmocka_unit_test(test_reset_needs_the_cause_known_gone),
		cmocka_unit_test(test_windup_contacts_counted),
		cmocka_unit_test(test_trip_log_ring),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, setup, NULL);
}
