/*
 * test_stepperd_pulse.c - stepperd's tick (drivers/stepper/stepperd_pulse.h)
 * driven tick by tick with a fake GPIO port (its own ops: it records every
 * output level, counts STEP rising edges with their DIR level, and plays
 * the limit switches) and real cmd and stepper channels in a test bus
 * instance, on a fake clock:
 *  - ENABLE deasserted until the first record is out, then asserted; no
 *    cmd reader or no record yet: command 0, state STARTING;
 *  - the polarities of DIR (dir_feed_high) and ENABLE (enable_active_low);
 *  - a stale cmd (heartbeat older than cmd_stale_s) or a dead writer: the
 *    feed ramps to 0 at exactly a_max per tick, state CMD_STALE;
 *  - a hit switch halts a motion toward it at once, refuses commands
 *    toward it and allows the way back; a failed read of the switches
 *    stops everything;
 *  - one record per publish_s on the planned-time grid, also across an
 *    overrun, with the overruns in step_overruns;
 *  - the tick allocates nothing (every heap call counted, ALLOC_WRAP) and
 *    makes no system call (seccomp strict mode kills it if it does).
 */
#include <linux/seccomp.h>
#include <math.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>
#include <stdio.h>
#include <string.h>

#include "drivers/stepper/stepperd_pulse.h"
#include "tests/alloc_count.h"
#include "tests/testutil.h"

#define TICK_NS 100000
#define T0_NS 1000000000000LL
#define V_MAX 0.002
#define A_MAX 0.1
#define STEP_M 0.625e-6

struct fake {
	struct gpio_port port;
	uint32_t inputs;
	int get_rc;
	uint32_t last;
	uint64_t sets;
	int64_t rises, rises_feed, rises_retract, pos;
	bool dir_feed_high;
	int64_t enabled_sets;       /* set calls with ENABLE asserted */
	uint64_t head_at_enable;    /* stepper records out at the first enabled set */
	bool enable_active_low;
	struct bus_reader *stepper_r;
};

static int fset(struct gpio_port *p, uint32_t out, int64_t now_ns)
{
	(void)now_ns;
	struct fake *f = p->impl;
	f->sets++;
	bool dir_feed = ((out & GPIO_OUT_DIR) != 0) == f->dir_feed_high;
	if ((out & GPIO_OUT_STEP) && !(f->last & GPIO_OUT_STEP)) {
		f->rises++;
		if (dir_feed)
			f->rises_feed++;
		else
			f->rises_retract++;
		f->pos += dir_feed ? 1 : -1;
	}
	bool enabled = ((out & GPIO_OUT_ENABLE) != 0) != f->enable_active_low;
	if (enabled && f->enabled_sets++ == 0)
		f->head_at_enable = bus_reader_head(f->stepper_r);
	f->last = out;
	p->last_out = out;
	return 0;
}

static int fget(struct gpio_port *p, uint32_t *in)
{
	struct fake *f = p->impl;
	*in = f->get_rc < 0 ? 0 : f->inputs;
	return f->get_rc;
}

static void fclose_(struct gpio_port *p)
{
	(void)p;
}

static const struct gpio_port_ops fake_ops = { fset, fget, fclose_ };

struct rig {
	const char *inst;
	struct fake f;
	struct bus_writer *cmd_w, *stepper_w;
	struct bus_reader *cmd_r, *stepper_r;
	struct stepperd_pulse s;
	uint64_t k;                 /* ticks done */
	uint64_t overruns;
};

static struct stepperd_pulse_cfg cfg_default(void)
{
	return (struct stepperd_pulse_cfg){
		.dda = { .step_m = STEP_M, .v_max_m_s = V_MAX, .a_max_m_s2 = A_MAX,
			 .tick_ns = TICK_NS, .pulse_ns = 5000, .dir_setup_ns = 5000 },
		.enable_active_low = true,
		.dir_feed_high = true,
		.cmd_stale_ns = 50000000,
		.publish_ns = 1000000,
	};
}

static void rig_open(struct rig *r, const char *tag, const struct stepperd_pulse_cfg *c)
{
	memset(r, 0, sizeof *r);
	r->inst = tu_instance(tag);
	tu_cleanup_channel(r->inst, CH_CMD);
	tu_cleanup_channel(r->inst, CH_STEPPER);
	r->cmd_w = bus_writer_open(r->inst, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec), NULL);
	struct bus_writer_opts o = { .capacity = 1u << 16, .gid = (gid_t)-1 };
	r->stepper_w = bus_writer_open(r->inst, CH_STEPPER, CH_TYPE_STEPPER,
				       sizeof(struct ch_stepper_rec), &o);
	assert_non_null(r->cmd_w);
	assert_non_null(r->stepper_w);
	r->cmd_r = bus_reader_open(r->inst, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec),
				   BUS_FROM_HEAD);
	r->stepper_r = bus_reader_open(r->inst, CH_STEPPER, CH_TYPE_STEPPER,
				       sizeof(struct ch_stepper_rec), BUS_FROM_OLDEST);
	assert_non_null(r->cmd_r);
	assert_non_null(r->stepper_r);
	r->f.port = (struct gpio_port){ .ops = &fake_ops, .impl = &r->f };
	r->f.dir_feed_high = c->dir_feed_high;
	r->f.enable_active_low = c->enable_active_low;
	r->f.stepper_r = r->stepper_r;
	stepperd_pulse_init(&r->s, c, &r->f.port, r->stepper_w);
	r->f.last = r->s.outputs;
}

static void rig_close(struct rig *r)
{
	bus_reader_close(r->cmd_r);
	bus_reader_close(r->stepper_r);
	bus_writer_close(r->cmd_w);
	bus_writer_close(r->stepper_w);
}

static int64_t now_of(const struct rig *r)
{
	return T0_NS + (int64_t)(r->k + r->overruns) * TICK_NS;
}

static void cmd_publish(struct rig *r, double feed_m_s)
{
	struct ch_cmd_rec c = { .h.t_ns = now_of(r), .feed_m_s = feed_m_s };
	bus_writer_publish(r->cmd_w, &c, now_of(r));
}

static void tick(struct rig *r)
{
	struct rt_tick t = { .cycle = r->k, .planned_ns = now_of(r), .wake_ns = now_of(r) + 20000,
			     .overruns = r->overruns, .fifo = true };
	stepperd_pulse_tick(&r->s, &t);
	r->k++;
}

/* n ticks, publishing feed_m_s before each when publish is set. */
static void run(struct rig *r, uint64_t n, bool publish, double feed_m_s)
{
	for (uint64_t i = 0; i < n; i++) {
		if (publish)
			cmd_publish(r, feed_m_s);
		tick(r);
	}
}

static bool enable_asserted(const struct rig *r)
{
	return ((r->s.outputs & GPIO_OUT_ENABLE) != 0) != r->s.c.enable_active_low;
}

static void test_enable_after_first_record_and_zero_without_cmd(void **state)
{
	(void)state;
	struct stepperd_pulse_cfg c = cfg_default();
	struct rig r;
	rig_open(&r, "pstart", &c);
	assert_false(enable_asserted(&r));
	assert_int_equal(r.s.outputs & GPIO_OUT_ENABLE, GPIO_OUT_ENABLE); /* active low: high */
	/* a command is on the channel, but the reader is not handed over yet */
	run(&r, 2000, true, V_MAX);
	assert_int_equal(r.f.enabled_sets, 2000);
	assert_int_equal(r.f.head_at_enable, 1); /* the first record was out first */
	assert_int_equal(r.f.rises, 0);
	struct ch_stepper_rec rec;
	assert_int_equal(bus_reader_latest(r.stepper_r, &rec), 1);
	assert_int_equal(rec.state, STEPPERD_STARTING);
	assert_true(rec.feed_cmd_m_s == 0 && rec.feed_m_s == 0 && rec.pos_steps == 0);
	rig_close(&r);

	/* a second rig: handed over at once, the writer alive (heartbeat) but
	 * no record published yet: still 0 */
	rig_open(&r, "pstart2", &c);
	stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
	for (int i = 0; i < 1000; i++) {
		bus_writer_heartbeat(r.cmd_w, now_of(&r));
		tick(&r);
	}
	assert_int_equal(bus_reader_latest(r.stepper_r, &rec), 1);
	assert_int_equal(rec.state, STEPPERD_STARTING);
	assert_int_equal(r.f.rises, 0);
	/* fresh records: it follows */
	run(&r, 400, true, V_MAX);
	assert_int_equal(bus_reader_latest(r.stepper_r, &rec), 1);
	assert_int_equal(rec.state, STEPPERD_RUNNING);
	assert_true(fabs(r.s.dda.v_m_s - V_MAX) < 1e-12);
	assert_true(r.f.rises > 0);
	assert_int_equal(r.f.pos, r.s.dda.pos_steps);
	rig_close(&r);
}

static void test_polarity_of_dir_and_enable(void **state)
{
	(void)state;
	for (int combo = 0; combo < 4; combo++) {
		struct stepperd_pulse_cfg c = cfg_default();
		c.enable_active_low = combo & 1;
		c.dir_feed_high = (combo & 2) != 0;
		struct rig r;
		rig_open(&r, "ppol", &c);
		stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
		/* feed: every step rises with DIR at the feed level */
		run(&r, 1000, true, V_MAX);
		assert_true(r.f.rises_feed > 100);
		assert_int_equal(r.f.rises_retract, 0);
		bool dir_high = (r.s.outputs & GPIO_OUT_DIR) != 0;
		assert_int_equal(dir_high, c.dir_feed_high);
		bool en_high = (r.s.outputs & GPIO_OUT_ENABLE) != 0;
		assert_int_equal(en_high, !c.enable_active_low);
		/* retract */
		run(&r, 2000, true, -V_MAX);
		assert_true(r.f.rises_retract > 100);
		dir_high = (r.s.outputs & GPIO_OUT_DIR) != 0;
		assert_int_equal(dir_high, !c.dir_feed_high);
		assert_int_equal(r.f.pos, r.s.dda.pos_steps);
		/* disabled at the end: ENABLE at its deasserted level, STEP low */
		assert_int_equal(stepperd_pulse_disable(&r.s, now_of(&r)), 0);
		en_high = (r.s.outputs & GPIO_OUT_ENABLE) != 0;
		assert_int_equal(en_high, c.enable_active_low);
		assert_int_equal(r.s.outputs & GPIO_OUT_STEP, 0);
		struct ch_stepper_rec rec;
		assert_int_equal(bus_reader_latest(r.stepper_r, &rec), 1);
		assert_int_equal(rec.state, STEPPERD_STOPPED);
		rig_close(&r);
	}
}

/* Ticks until v is 0, checking each tick lowers it by exactly a_max * tick. */
static uint64_t expect_ramp_down(struct rig *r, uint32_t want_state)
{
	const double dv = A_MAX * TICK_NS * 1e-9;
	uint64_t n = 0;
	while (r->s.dda.v_m_s > 0) {
		double v0 = r->s.dda.v_m_s;
		tick(r);
		n++;
		double want = v0 - dv > 0 ? v0 - dv : 0;
		if (fabs(r->s.dda.v_m_s - want) > 1e-12)
			fail_msg("tick %llu of the ramp: v %.12g, expected %.12g", (unsigned long long)n,
				 r->s.dda.v_m_s, want);
		assert_int_equal(r->s.state, want_state);
		assert_true(r->s.cmd_m_s == 0);
		assert_true(n < 100000);
	}
	return n;
}

static void test_stale_cmd_ramps_to_zero_at_a_max(void **state)
{
	(void)state;
	struct stepperd_pulse_cfg c = cfg_default();
	struct rig r;
	rig_open(&r, "pstale", &c);
	stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
	run(&r, 1000, true, V_MAX); /* cruise after 200 ticks */
	assert_true(fabs(r.s.dda.v_m_s - V_MAX) < 1e-12);
	int64_t last_hb = now_of(&r) - TICK_NS;
	/* the cmd stops; it holds the speed for cmd_stale_s, then ramps */
	uint64_t held = 0;
	while (r.s.state == STEPPERD_RUNNING || held == 0) {
		tick(&r);
		held++;
		assert_true(held < 100000);
	}
	assert_int_equal(r.s.state, STEPPERD_CMD_STALE);
	int64_t wake_stale = now_of(&r) - TICK_NS + 20000;
	printf("stale after %.4f s without cmd (window 0.05 s)\n", (double)(wake_stale - last_hb) * 1e-9);
	assert_true(wake_stale - last_hb > c.cmd_stale_ns);
	assert_true(wake_stale - last_hb <= c.cmd_stale_ns + TICK_NS);
	/* the stale tick itself already ramped by one step */
	assert_true(fabs(r.s.dda.v_m_s - (V_MAX - A_MAX * TICK_NS * 1e-9)) < 1e-12);
	uint64_t n = expect_ramp_down(&r, STEPPERD_CMD_STALE) + 1;
	printf("ramp to 0 in %llu ticks (v_max / a_max = %g ticks)\n", (unsigned long long)n,
	       V_MAX / A_MAX / (TICK_NS * 1e-9));
	assert_true(n >= 199 && n <= 201);
	struct ch_stepper_rec rec;
	run(&r, 20, false, 0);
	assert_int_equal(bus_reader_latest(r.stepper_r, &rec), 1);
	assert_int_equal(rec.state, STEPPERD_CMD_STALE);
	assert_true(rec.feed_m_s == 0 && rec.feed_cmd_m_s == 0);
	assert_int_equal(r.f.pos, rec.pos_steps);

	/* fresh again, then the writer found dead: a fresh heartbeat is not enough */
	run(&r, 1000, true, V_MAX);
	assert_int_equal(r.s.state, STEPPERD_RUNNING);
	stepperd_pulse_set_cmd_dead(&r.s, true);
	cmd_publish(&r, V_MAX);
	tick(&r);
	assert_int_equal(r.s.state, STEPPERD_CMD_STALE);
	while (r.s.dda.v_m_s > 0) {
		double v0 = r.s.dda.v_m_s;
		cmd_publish(&r, V_MAX);
		tick(&r);
		assert_true(fabs(r.s.dda.v_m_s - fmax(0, v0 - A_MAX * TICK_NS * 1e-9)) < 1e-12);
	}
	stepperd_pulse_set_cmd_dead(&r.s, false);
	run(&r, 10, true, V_MAX);
	assert_int_equal(r.s.state, STEPPERD_RUNNING);
	/* a stop request: the same ramp, state STOPPING */
	run(&r, 1000, true, V_MAX);
	stepperd_pulse_stop(&r.s);
	cmd_publish(&r, V_MAX);
	tick(&r);
	assert_int_equal(r.s.state, STEPPERD_STOPPING);
	assert_true(r.s.cmd_m_s == 0);
	assert_int_equal(r.f.pos, r.s.dda.pos_steps);
	rig_close(&r);
}

static void test_limit_halts_refuses_toward_allows_away(void **state)
{
	(void)state;
	struct stepperd_pulse_cfg c = cfg_default();
	struct rig r;
	rig_open(&r, "plimit", &c);
	stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
	run(&r, 1000, true, V_MAX);
	assert_true(fabs(r.s.dda.v_m_s - V_MAX) < 1e-12);

	/* feed end hit while feeding at full speed: halted in that very tick */
	r.f.inputs = GPIO_IN_LIMIT_LOWER;
	int64_t rises = r.f.rises, pos = r.s.dda.pos_steps;
	run(&r, 1, true, V_MAX);
	assert_true(r.s.dda.v_m_s == 0);
	assert_int_equal(r.s.state, STEPPERD_LIMIT);
	assert_int_equal(r.s.limits, CH_LIMIT_LOWER);
	run(&r, 5000, true, V_MAX); /* feed refused */
	assert_int_equal(r.f.rises, rises);
	assert_int_equal(r.s.dda.pos_steps, pos);
	assert_true(r.s.cmd_m_s == 0);
	struct ch_stepper_rec rec;
	assert_int_equal(bus_reader_latest(r.stepper_r, &rec), 1);
	assert_true(rec.limits == CH_LIMIT_LOWER && rec.state == STEPPERD_LIMIT && rec.feed_m_s == 0);
	/* retract allowed */
	run(&r, 3000, true, -V_MAX);
	assert_true(r.f.rises_retract > 100);
	assert_true(r.s.dda.pos_steps < pos);
	assert_true(r.s.dda.v_m_s < 0);
	/* the retract end: retract halted at once, feed allowed */
	r.f.inputs = GPIO_IN_LIMIT_UPPER;
	run(&r, 1, true, -V_MAX);
	assert_true(r.s.dda.v_m_s == 0);
	int64_t retract = r.f.rises_retract;
	run(&r, 2000, true, -V_MAX);
	assert_int_equal(r.f.rises_retract, retract);
	int64_t feed = r.f.rises_feed;
	run(&r, 2000, true, V_MAX);
	assert_true(r.f.rises_feed > feed + 100);
	/* switches unreadable: no motion either way */
	r.f.inputs = 0;
	r.f.get_rc = -5;
	run(&r, 1, true, V_MAX);
	assert_true(r.s.dda.v_m_s == 0);
	int64_t all = r.f.rises;
	run(&r, 1000, true, V_MAX);
	run(&r, 1000, true, -V_MAX);
	assert_int_equal(r.f.rises, all);
	assert_true(atomic_load(&r.s.port_errors) >= 2001);
	assert_int_equal(atomic_load(&r.s.last_port_err), -5);
	assert_int_equal(r.f.pos, r.s.dda.pos_steps);
	rig_close(&r);
}

/* A bouncing switch: hit counts at once, release only after reading clear
 * for limit_release_ns without a break. */
static void test_limit_release_is_debounced(void **state)
{
	(void)state;
	struct stepperd_pulse_cfg c = cfg_default();
	c.limit_release_ns = 20000000; /* 20 ms = 200 ticks */
	struct rig r;
	rig_open(&r, "pdebounce", &c);
	stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
	run(&r, 1000, true, V_MAX);
	r.f.inputs = GPIO_IN_LIMIT_LOWER;
	run(&r, 1, true, V_MAX);
	assert_true(r.s.dda.v_m_s == 0);
	int64_t rises = r.f.rises;
	/* chatter: clear for 150 ticks, hit for 1, clear for 150: still hit */
	r.f.inputs = 0;
	run(&r, 150, true, V_MAX);
	r.f.inputs = GPIO_IN_LIMIT_LOWER;
	run(&r, 1, true, V_MAX);
	r.f.inputs = 0;
	run(&r, 150, true, V_MAX);
	assert_int_equal(r.s.limits, CH_LIMIT_LOWER);
	assert_int_equal(r.f.rises, rises);
	/* clear for the whole release time: released, the feed resumes */
	run(&r, 60, true, V_MAX);
	assert_int_equal(r.s.limits, 0);
	run(&r, 1000, true, V_MAX);
	assert_true(r.f.rises > rises + 10);
	rig_close(&r);
}

static void test_publish_period_on_the_planned_grid(void **state)
{
	(void)state;
	struct stepperd_pulse_cfg c = cfg_default();
	struct rig r;
	rig_open(&r, "ppub", &c);
	stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
	run(&r, 10000, true, V_MAX); /* 1 s */
	struct ch_stepper_rec rec, prev = { 0 };
	uint64_t lost, n = 0;
	while (bus_reader_next(r.stepper_r, &rec, &lost) == 1) {
		assert_int_equal(lost, 0);
		if (n++)
			assert_int_equal(rec.h.t_ns - prev.h.t_ns, 1000000);
		assert_true(fabs(rec.pos_m - (double)rec.pos_steps * STEP_M) < 1e-15);
		prev = rec;
	}
	assert_int_equal(n, 1000);
	/* an overrun of 25 periods: the next tick publishes, the grid goes on
	 * from there, and the overruns are counted in step_overruns */
	r.overruns = 25;
	run(&r, 1, true, V_MAX);
	assert_int_equal(bus_reader_next(r.stepper_r, &rec, &lost), 1);
	assert_int_equal(rec.h.t_ns - prev.h.t_ns, 1000000 + 25 * TICK_NS);
	assert_int_equal(rec.step_overruns, 25);
	prev = rec;
	run(&r, 9, true, V_MAX);
	assert_int_equal(bus_reader_next(r.stepper_r, &rec, &lost), 0);
	run(&r, 1, true, V_MAX);
	assert_int_equal(bus_reader_next(r.stepper_r, &rec, &lost), 1);
	assert_int_equal(rec.h.t_ns - prev.h.t_ns, 1000000);
	rig_close(&r);
}

static void test_tick_allocates_nothing(void **state)
{
	(void)state;
	struct stepperd_pulse_cfg c = cfg_default();
	struct rig r;
	rig_open(&r, "palloc", &c);
	stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
	long total = 0;
	for (int i = 0; i < 40000; i++) {
		cmd_publish(&r, (i / 5000) % 2 ? -V_MAX : V_MAX);
		r.f.inputs = (i / 7000) % 3 == 2 ? GPIO_IN_LIMIT_LOWER : 0;
		alloc_count_zero();
		alloc_counting = 1;
		tick(&r);
		alloc_counting = 0;
		total += alloc_count_total();
	}
	printf("heap calls in 40000 ticks: %ld (steps %lld)\n", total, (long long)r.f.rises);
	assert_int_equal(total, 0);
	assert_true(r.f.rises > 1000);
	rig_close(&r);
}

static void test_tick_makes_no_system_call(void **state)
{
	(void)state;
	struct stepperd_pulse_cfg c = cfg_default();
	struct rig r;
	rig_open(&r, "psys", &c);
	stepperd_pulse_offer_cmd(&r.s, r.cmd_r);
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		if (prctl(PR_SET_SECCOMP, SECCOMP_MODE_STRICT) != 0)
			syscall(SYS_exit, 3);
		for (int i = 0; i < 20000; i++) {
			cmd_publish(&r, (i / 4000) % 2 ? -V_MAX : V_MAX);
			r.f.inputs = (i / 3000) % 4 == 3 ? GPIO_IN_LIMIT_UPPER : 0;
			tick(&r);
		}
		syscall(SYS_exit, r.f.rises > 1000 ? 0 : 4);
	}
	int st = tu_wait_child(pid, 10000);
	if (WIFSIGNALED(st))
		fail_msg("killed by signal %d: the tick made a system call", WTERMSIG(st));
	assert_int_equal(WEXITSTATUS(st), 0);
	rig_close(&r);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_enable_after_first_record_and_zero_without_cmd),
		cmocka_unit_test(test_polarity_of_dir_and_enable),
		cmocka_unit_test(test_stale_cmd_ramps_to_zero_at_a_max),
		cmocka_unit_test(test_limit_halts_refuses_toward_allows_away),
		cmocka_unit_test(test_limit_release_is_debounced),
		cmocka_unit_test(test_publish_period_on_the_planned_grid),
		cmocka_unit_test(test_tick_allocates_nothing),
		cmocka_unit_test(test_tick_makes_no_system_call),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
