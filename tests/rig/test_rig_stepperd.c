/*
 * test_rig_stepperd.c - stepperd against rigsim's virtual GPIO chip, both as
 * processes on a private bus instance, the test playing rtloop (cmd):
 *   - a feed at the maximum rate: the carriage rigsim counted equals
 *     stepperd's position exactly (no step lost between them, no gpio-out
 *     record lost), and the distance is the commanded one within the
 *     command's own timing; in rigsim's truth, step by step, the carriage
 *     ramps up at the configured acceleration and runs at the maximum
 *     rate (a trapezoid fitted to the counted steps);
 *   - the feed-end switch: motion stops at it, feeding further is refused,
 *     retracting moves away;
 *   - a switch that bounces when hit: the carriage does not creep on into it;
 *   - a switch stuck hit: no feed at all, retract works;
 *   - a stale cmd: the feed stops on stepperd's own authority.
 * The rock face is put out of reach so the carriage moves freely.
 */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "shm/channels.h"
#include "tests/rig/rig_harness.h"
#include "tests/testutil.h"

#define STEP_M (0.002 / (200 * 16)) /* [axial] defaults: 0.625 um */

static char link_set[256];

struct rig {
	struct rig_proc p[2];
	struct bus_reader *tr, *sr;
	struct bus_writer *cw;
	struct ch_truth_rec t;
	struct ch_stepper_rec s;
};

static struct rig *up; /* the rig of the running test, for the teardown */

/* cmocka teardown: a failed test leaves its processes and channels behind */
static int teardown(void **state)
{
	(void)state;
	if (!up)
		return 0;
	rig_stop(&up->p[1], 5000);
	rig_stop(&up->p[0], 5000);
	bus_reader_close(up->tr);
	bus_reader_close(up->sr);
	bus_writer_close(up->cw);
	up = NULL;
	return 0;
}

static void rig_up(struct rig *r, const char *const *sim_sets)
{
	memset(r, 0, sizeof *r);
	up = r;
	const char *sargs[RIG_MAX_ARGS];
	size_t n = 0;
	const char *base[] = { "--set", link_set, "--set", "axial.rock_face_m=0.5" };
	for (size_t i = 0; i < 4; i++)
		sargs[n++] = base[i];
	for (size_t i = 0; sim_sets && sim_sets[i]; i++) {
		sargs[n++] = "--set";
		sargs[n++] = sim_sets[i];
	}
	sargs[n] = NULL;
	const char *xargs[] = { "--set", "stepperd.gpio=virtual", NULL };
	r->cw = rig_cmd_writer();
	rig_start(&r->p[0], "rigsim", RIGSIM_BIN, sargs);
	r->tr = rig_attach(CH_TRUTH, CH_TYPE_TRUTH, sizeof(struct ch_truth_rec), BUS_FROM_HEAD, 5000);
	/* a fresh rig each case (the new rigsim's carriage at 0): the last
	 * case's stepper channel goes, or stepperd would continue its position
	 * (stepperd.restore_position), as after a crash on the same rig */
	int un = bus_unlink(rig_inst, CH_STEPPER);
	if (un < 0 && un != -ENOENT)
		fail_msg("unlink the stepper channel: %s", strerror(-un));
	rig_start(&r->p[1], "stepperd", STEPPERD_BIN, xargs);
	r->sr = rig_attach(CH_STEPPER, CH_TYPE_STEPPER, sizeof(struct ch_stepper_rec), BUS_FROM_HEAD,
			   5000);
}

static void rig_down(struct rig *r)
{
	int rs = rig_stop(&r->p[1], 5000), rr = rig_stop(&r->p[0], 5000);
	if (rs != 0 || rr != 0)
		rig_dump(r->p, 2);
	assert_int_equal(rs, 0);
	assert_int_equal(rr, 0);
	bus_reader_close(r->tr);
	bus_reader_close(r->sr);
	bus_writer_close(r->cw);
	up = NULL;
}

/* Commands feed for ms (publishing cmd at 1 kHz unless `silent`), then
 * reads the latest truth and stepper records. */
static void hold(struct rig *r, double feed, int ms, bool silent)
{
	int64_t t0 = bus_now_ns();
	while (bus_now_ns() - t0 < (int64_t)ms * 1000000) {
		if (!silent)
			rig_cmd(r->cw, feed, 0);
		tu_sleep_ms(1);
	}
	assert_int_equal(bus_reader_latest(r->tr, &r->t), 1);
	assert_int_equal(bus_reader_latest(r->sr, &r->s), 1);
}

static void expect_same_carriage(struct rig *r)
{
	if (r->t.carriage_steps != r->s.pos_steps || r->t.gpio_lost != 0) {
		rig_dump(r->p, 2);
		fail_msg("rigsim counted %lld steps (%llu edge records lost), stepperd says %lld",
			 (long long)r->t.carriage_steps, (unsigned long long)r->t.gpio_lost,
			 (long long)r->s.pos_steps);
	}
	assert_true(fabs(r->t.carriage_m - (double)r->t.carriage_steps * STEP_M) < 1e-12);
}

#define V_MAX 0.002  /* stepperd.v_max_m_s */
#define A_MAX 0.1    /* stepperd.a_max_m_s2 */
#define NTRUTH 4096

/* Steps of a trapezoid start at t0 with acceleration a to V_MAX. */
static double ramp_steps(double t, double t0, double a)
{
	double u = t - t0;
	if (u <= 0)
		return 0;
	double tr = V_MAX / a;
	double m = u < tr ? 0.5 * a * u * u : 0.5 * V_MAX * tr + V_MAX * (u - tr);
	return floor(m / STEP_M + 1e-9);
}

/* The acceleration of the feed's start in rigsim's counted steps: a and
 * t0 of the trapezoid that fits the first 100 ms of motion best (least
 * squares over a grid: a from 0.01 to 1 m/s^2, t0 by 0.05 ms). */
static double fitted_acceleration(const double *t, const int64_t *n, size_t cnt, double t_first)
{
	double best = INFINITY, best_a = NAN;
	for (int ia = 0; ia <= 200; ia++) {
		double a = 0.01 * pow(100.0, ia / 200.0);
		for (double t0 = t_first - 0.01; t0 <= t_first; t0 += 5e-5) {
			double e = 0;
			for (size_t i = 0; i < cnt; i++) {
				if (t[i] < t_first - 0.005 || t[i] > t_first + 0.1)
					continue;
				double d = (double)n[i] - ramp_steps(t[i], t0, a);
				e += d * d;
			}
			if (e < best) {
				best = e;
				best_a = a;
			}
		}
	}
	return best_a;
}

static void test_feed_at_max_rate_no_step_lost(void **state)
{
	(void)state;
	static struct rig r;
	rig_up(&r, NULL);
	hold(&r, 0, 300, false);
	assert_int_equal(r.t.carriage_steps, 0);
	uint64_t over0 = r.s.step_overruns;
	struct ch_truth_rec tr;
	while (bus_reader_next(r.tr, &tr, NULL) == 1) /* from here on, every truth record */
		;
	int64_t t0 = bus_now_ns();
	hold(&r, 0.002, 1000, false); /* v_max: 3200 microsteps/s */
	int64_t t1 = bus_now_ns();
	hold(&r, 0, 300, false);
	expect_same_carriage(&r);
	static double tt[NTRUTH];
	static int64_t tn[NTRUTH];
	size_t cnt = 0;
	uint64_t lost = 0, l;
	while (cnt < NTRUTH && bus_reader_next(r.tr, &tr, &l) == 1) {
		lost += l;
		tt[cnt] = tr.model_t_s;
		tn[cnt++] = tr.carriage_steps;
	}
	assert_int_equal(lost, 0);
	assert_true(cnt > 1000);
	/* the first step, and the rate in the middle of the run (a least
	 * squares line over its middle 600 ms) */
	size_t i1 = 0;
	while (i1 < cnt && tn[i1] == 0)
		i1++;
	assert_true(i1 < cnt && i1 > 0);
	double sx = 0, sy = 0, sxx = 0, sxy = 0;
	size_t m = 0;
	for (size_t i = i1; i < cnt; i++) {
		if (tt[i] < tt[i1] + 0.2 || tt[i] > tt[i1] + 0.8)
			continue;
		double x = tt[i] - tt[i1], y = (double)tn[i];
		sx += x, sy += y, sxx += x * x, sxy += x * y, m++;
	}
	double rate = ((double)m * sxy - sx * sy) / ((double)m * sxx - sx * sx);
	double a_fit = fitted_acceleration(tt, tn, cnt, tt[i1]);
	print_message("rigsim's truth: %zu records, rate %.1f steps/s (v_max %.0f), start "
		      "fitted by a trapezoid of %.4f m/s^2 (a_max %.2f)\n",
		      cnt, rate, V_MAX / STEP_M, a_fit, A_MAX);
	/* never above the maximum rate; below it only by the pulse ticks this
	 * loaded machine skipped (the generator does not run in them), with
	 * a margin for their falling unevenly */
	const double skipped_frac = (double)(r.s.step_overruns - over0) * 1e-4 /
				    ((double)(t1 - t0) * 1e-9);
	assert_true(rate <= 1.005 * V_MAX / STEP_M);
	assert_true(rate >= (1 - skipped_frac) * 0.97 * V_MAX / STEP_M);
	/* a model step (1 ms) of time resolution over a 20 ms ramp: within 30% */
	assert_true(fabs(a_fit - A_MAX) < 0.3 * A_MAX);
	double commanded_s = (double)(t1 - t0) * 1e-9;
	/* the ramps' triangles cancel; pulse-thread ticks this loaded machine
	 * skipped are time the generator did not run */
	uint64_t skipped = r.s.step_overruns - over0;
	double run_s = commanded_s - (double)skipped * 1e-4;
	double expect = 0.002 * run_s / STEP_M;
	print_message("fed %lld microsteps (%.4f mm) for %.4f s at 3200/s commanded, %llu pulse "
		      "ticks skipped: expected %.1f..%.1f; rigsim counted %llu edges, %llu records lost\n",
		      (long long)r.s.pos_steps, r.s.pos_m * 1e3, commanded_s,
		      (unsigned long long)skipped, expect, 0.002 * commanded_s / STEP_M,
		      (unsigned long long)r.t.step_edges,
		      (unsigned long long)r.t.gpio_lost);
	/* the command's own edges are only as sharp as this test's 1 ms loop
	 * (4 ms: 13 steps); a skipped tick loses at most its own time (the
	 * generator's per-tick accuracy is test_stepperd_daemon's) */
	double full = 0.002 * commanded_s / STEP_M;
	assert_true((double)r.s.pos_steps >= expect - 13 && (double)r.s.pos_steps <= full + 13);
	assert_int_equal(r.t.steps_disabled, 0);
	/* and back */
	hold(&r, -0.002, 500, false);
	hold(&r, 0, 200, false);
	expect_same_carriage(&r);
	rig_down(&r);
}

static void test_limit_stops_and_only_retract_moves(void **state)
{
	(void)state;
	static struct rig r;
	const char *sim[] = { "emulator.limit_lower_m=0.0012", NULL };
	rig_up(&r, sim);
	hold(&r, 0, 200, false);
	hold(&r, 0.002, 1200, false); /* reaches 1.2 mm after about 0.6 s */
	expect_same_carriage(&r);
	int64_t at = r.s.pos_steps;
	print_message("stopped at %.4f mm (switch at 1.2000 mm), limits 0x%x, state %u\n",
		      r.s.pos_m * 1e3, r.s.limits, r.s.state);
	assert_true(r.s.limits & CH_LIMIT_LOWER);
	assert_true(r.t.limits & CH_LIMIT_LOWER);
	assert_true(r.s.pos_m >= 0.0012 && r.s.pos_m < 0.0012 + 4 * STEP_M);
	assert_true(r.s.feed_m_s == 0);
	hold(&r, 0.002, 300, false); /* feeding on is refused */
	assert_int_equal(r.s.pos_steps, at);
	hold(&r, -0.001, 300, false); /* retract moves away */
	hold(&r, 0, 100, false);
	expect_same_carriage(&r);
	assert_true(r.s.pos_steps < at - 100);
	assert_false(r.s.limits & CH_LIMIT_LOWER);
	rig_down(&r);
}

static void test_bouncing_switch_no_creep(void **state)
{
	(void)state;
	static struct rig r;
	const char *sim[] = { "emulator.limit_lower_m=0.0012", "emulator.limit_fault=bounce",
			      "emulator.limit_fault_switch=lower", "emulator.bounce_s=0.03", NULL };
	rig_up(&r, sim);
	hold(&r, 0, 200, false);
	hold(&r, 0.002, 1500, false);
	expect_same_carriage(&r);
	print_message("bouncing switch: stopped at %.4f mm (switch at 1.2000 mm)\n", r.s.pos_m * 1e3);
	assert_true(r.s.pos_m < 0.0012 + 4 * STEP_M);
	rig_down(&r);
}

static void test_stuck_switch_refuses_feed(void **state)
{
	(void)state;
	static struct rig r;
	const char *sim[] = { "emulator.limit_fault=stuck_hit", "emulator.limit_fault_switch=lower",
			      NULL };
	rig_up(&r, sim);
	hold(&r, 0.002, 500, false);
	assert_int_equal(r.s.pos_steps, 0);
	assert_true(r.s.limits & CH_LIMIT_LOWER);
	hold(&r, -0.001, 300, false);
	hold(&r, 0, 100, false);
	expect_same_carriage(&r);
	assert_true(r.s.pos_steps < -100);
	rig_down(&r);
}

static void test_stale_cmd_stops_the_feed(void **state)
{
	(void)state;
	static struct rig r;
	rig_up(&r, NULL);
	hold(&r, 0, 200, false);
	hold(&r, 0.002, 500, false);
	int64_t moving = r.s.pos_steps;
	hold(&r, 0, 300, true); /* cmd silent: stale after stepperd.cmd_stale_s = 50 ms */
	int64_t stopped = r.s.pos_steps;
	hold(&r, 0, 300, true);
	expect_same_carriage(&r);
	print_message("cmd went silent at step %lld; stopped at %lld (%lld more), state %u\n",
		      (long long)moving, (long long)stopped, (long long)(stopped - moving),
		      r.s.state);
	assert_int_equal(r.s.pos_steps, stopped);
	/* at most 50 ms at 3200/s, the ramp (32 steps) and this test's loop */
	assert_true(stopped - moving < 160 + 32 + 40);
	assert_true(r.s.feed_m_s == 0);
	rig_down(&r);
}

int main(void)
{
	tu_filter_from_env();
	rig_setup("rigsd");
	static char link_path[200];
	snprintf(link_path, sizeof link_path, "%s/xbee", rig_dir);
	snprintf(link_set, sizeof link_set, "emulator.xbee_link=%s", link_path);
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_feed_at_max_rate_no_step_lost, teardown),
		cmocka_unit_test_teardown(test_limit_stops_and_only_retract_moves, teardown),
		cmocka_unit_test_teardown(test_bouncing_switch_no_creep, teardown),
		cmocka_unit_test_teardown(test_stuck_switch_refuses_feed, teardown),
		cmocka_unit_test_teardown(test_stale_cmd_stops_the_feed, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
