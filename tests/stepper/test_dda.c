/*
 * test_dda.c - the step generator's timing contract, checked tick by tick on
 * the line levels it outputs: exact pulse width, minimum low time, DIR only
 * with STEP low, never within the hold time after a STEP rising edge (a
 * reversal at once after a step waits it out exactly) nor within the setup
 * time before one, every
 * edge counted in the position; and the motion itself: the step rate at a
 * constant speed, the acceleration limit, the travel of a move.
 */
#include <math.h>
#include <stdlib.h>

#include "drivers/stepper/dda.h"
#include "tests/testutil.h"

static const struct dda_params P = {
	.step_m = 0.625e-6,
	.v_max_m_s = 0.002,
	.a_max_m_s2 = 0.05,
	.tick_ns = 10000,     /* 100 kHz pulse thread */
	.pulse_ns = 25000,    /* 3 ticks high, then 3 low at least */
	.dir_setup_ns = 45000, /* 5 ticks */
	.dir_hold_ns = 75000,  /* 8 ticks: longer than a pulse, so it binds */
};

struct checker {
	struct dda_out prev;
	uint32_t high_run, low_run, since_dir, since_rise;
	int64_t edges;
	uint64_t ticks;
	uint32_t pulse_ticks, setup_ticks, hold_ticks;
	uint64_t dir_changes;
};

static void check_tick(struct checker *c, const struct dda_out *o)
{
	if (c->ticks > 0) {
		if (o->dir_feed != c->prev.dir_feed) {
			assert_false(o->step);      /* DIR moves only with STEP low */
			assert_false(c->prev.step);
			assert_true(c->since_rise >= c->hold_ticks);
			c->since_dir = 0;
			c->dir_changes++;
		}
		if (o->step && !c->prev.step) { /* rising edge */
			assert_true(c->low_run >= c->pulse_ticks);
			assert_true(c->since_dir >= c->setup_ticks);
			c->edges += o->dir_feed ? 1 : -1;
			c->high_run = 0;
			c->since_rise = 0;
		}
		if (!o->step && c->prev.step) { /* falling edge */
			assert_int_equal(c->high_run, c->pulse_ticks);
			c->low_run = 0;
		}
	}
	if (o->step)
		c->high_run++;
	else
		c->low_run++;
	c->since_dir++;
	c->since_rise++;
	c->prev = *o;
	c->ticks++;
}

static void checker_init(struct checker *c, const struct dda *d)
{
	*c = (struct checker){ .pulse_ticks = d->pulse_ticks, .setup_ticks = d->setup_ticks,
			       .hold_ticks = d->hold_ticks, .low_run = 1000, .since_dir = 1000,
			       .since_rise = 1000 };
}

static void test_params(void **state)
{
	(void)state;
	assert_null(dda_params_check(&P));
	struct dda_params p = P;
	p.v_max_m_s = 0.02; /* 32000 steps/s > 1 / (2 * 30 us) */
	assert_non_null(dda_params_check(&p));
	p = P;
	p.step_m = 0;
	assert_non_null(dda_params_check(&p));
	p = P;
	p.tick_ns = 0;
	assert_non_null(dda_params_check(&p));
	p = P;
	p.dir_hold_ns = -1;
	assert_non_null(dda_params_check(&p));
}

/* An acceleration limit so high the velocity flips in one tick: a reversal
 * commanded at the tick of a STEP rise changes DIR exactly hold_ticks
 * later (not at the end of the pulse, 4 ticks later), and the next step
 * rises setup_ticks after that. */
static void test_reversal_waits_out_the_dir_hold(void **state)
{
	(void)state;
	struct dda_params p = P;
	p.a_max_m_s2 = 1e4;
	struct dda d;
	dda_init(&d, &p, 0);
	assert_int_equal(d.hold_ticks, 8);
	struct checker c;
	checker_init(&c, &d);
	struct dda_out o;
	int rise = -1, i = 0;
	for (; i < 10000 && rise < 0; i++) {
		dda_tick(&d, P.v_max_m_s, &o);
		check_tick(&c, &o);
		if (c.since_rise == 1 && i > 100)
			rise = i;
	}
	assert_true(rise > 0);
	int dir_at = -1, next_rise = -1;
	for (; i < rise + 1000 && next_rise < 0; i++) {
		dda_tick(&d, -P.v_max_m_s, &o);
		check_tick(&c, &o);
		if (dir_at < 0 && !o.dir_feed)
			dir_at = i;
		if (dir_at >= 0 && c.since_rise == 1)
			next_rise = i;
	}
	assert_int_equal(dir_at - rise, (int)d.hold_ticks);
	assert_true(next_rise - dir_at >= (int)d.setup_ticks);
	assert_int_equal(c.edges, d.pos_steps);
}

static void test_constant_speed_rate(void **state)
{
	(void)state;
	struct dda d;
	dda_init(&d, &P, 0);
	struct checker c;
	checker_init(&c, &d);
	struct dda_out o;
	const double v = 0.001; /* 1600 steps/s */
	int64_t at_half = 0;
	for (int i = 0; i < 150000; i++) { /* 1.5 s */
		dda_tick(&d, v, &o);
		check_tick(&c, &o);
		if (i == 50000 - 1)
			at_half = c.edges;
	}
	int64_t steps = c.edges - at_half; /* over 1 s, long after the ramp */
	assert_true(llabs(steps - 1600) <= 1);
	assert_int_equal(c.edges, d.pos_steps);
	assert_int_equal(d.late_steps, 0);
}

static void test_acceleration_limit_and_travel(void **state)
{
	(void)state;
	struct dda d;
	dda_init(&d, &P, 1000);
	struct dda_out o;
	double prev = 0, travel_m = 0;
	for (int i = 0; i < 20000; i++) { /* 0.2 s at the 2 mm/s limit command */
		dda_tick(&d, 1.0, &o);        /* beyond the speed limit: clamped */
		double dv = d.v_m_s - prev;
		assert_true(dv <= P.a_max_m_s2 * 1e-5 + 1e-15);
		assert_true(d.v_m_s <= P.v_max_m_s);
		prev = d.v_m_s;
		travel_m += d.v_m_s * 1e-5;
	}
	assert_true(fabs(d.v_m_s - P.v_max_m_s) < 1e-12); /* reached after 40 ms */
	for (int i = 0; i < 10000; i++) {
		dda_tick(&d, 0, &o);
		travel_m += d.v_m_s * 1e-5;
	}
	assert_true(d.v_m_s == 0);
	/* the steps made are the travel, within one step */
	assert_true(fabs((double)(d.pos_steps - 1000) * P.step_m - travel_m) <= P.step_m);
}

static void test_timing_contract_under_random_commands(void **state)
{
	(void)state;
	struct dda d;
	dda_init(&d, &P, 0);
	struct checker c;
	checker_init(&c, &d);
	struct dda_out o;
	srand(99);
	double v = 0;
	int reversals = 0;
	for (int i = 0; i < 400000; i++) { /* 4 s */
		if (i % 2000 == 0) {
			double nv = ((double)rand() / RAND_MAX * 2 - 1) * 0.003; /* beyond limits too */
			reversals += (nv > 0) != (v > 0);
			v = nv;
		}
		dda_tick(&d, v, &o);
		check_tick(&c, &o);
	}
	assert_true(reversals > 10);
	assert_int_equal(c.edges, d.pos_steps);
	/* and with reversals at full speed, where the hold binds */
	struct dda_params fast = P;
	fast.a_max_m_s2 = 1e4;
	dda_init(&d, &fast, 0);
	checker_init(&c, &d);
	for (int i = 0; i < 400000; i++) {
		if (i % 997 == 0)
			v = ((double)rand() / RAND_MAX * 2 - 1) * 0.003;
		dda_tick(&d, v, &o);
		check_tick(&c, &o);
	}
	assert_true(c.dir_changes > 100);
	assert_int_equal(c.edges, d.pos_steps);
}

static void test_halt(void **state)
{
	(void)state;
	struct dda d;
	dda_init(&d, &P, 0);
	struct dda_out o;
	for (int i = 0; i < 10000; i++)
		dda_tick(&d, 0.002, &o);
	int64_t at = d.pos_steps;
	dda_halt(&d);
	for (int i = 0; i < 1000; i++)
		dda_tick(&d, 0, &o);
	assert_true(d.pos_steps - at <= 1); /* at most the pulse already due */
	assert_true(d.v_m_s == 0);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_params),
		cmocka_unit_test(test_reversal_waits_out_the_dir_hold),
		cmocka_unit_test(test_constant_speed_rate),
		cmocka_unit_test(test_acceleration_limit_and_travel),
		cmocka_unit_test(test_timing_contract_under_random_commands),
		cmocka_unit_test(test_halt),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
