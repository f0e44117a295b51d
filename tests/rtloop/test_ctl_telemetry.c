/*
 * test_ctl_telemetry.c - the telemetry emulation against hand-computed
 * sequences: zero-order hold for T (also across a late step), pure delay
 * to within one control period (direct and depth / sound speed; changed
 * live, exact from the next step), the
 * quantiser's levels, steps and clipping, the composed down-hole path, the
 * axial path, and reconfiguration limits.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"
#include "rtloop/ctl_delay.h"
#include "rtloop/ctl_quant.h"
#include "rtloop/ctl_telemetry.h"
#include "rtloop/ctl_zoh.h"

#define MS 1000000LL /* ns */

static struct ctl_dh_sample smp(double w, double dw, uint32_t n)
{
	return (struct ctl_dh_sample){ .omega2_rad_s = w, .domega2_rad_s2 = dw, .count = n };
}

/* T = 4 ms at 1 ms steps, input = step index: held = 4 floor(k / 4). */
static void test_zoh_holds_for_T(void **state)
{
	(void)state;
	struct ctl_zoh z;
	ctl_zoh_init(&z, 0.004);
	for (int k = 0; k <= 40; k++) {
		struct ctl_dh_sample in = smp(k, -k, (uint32_t)k), out;
		bool latched = ctl_zoh_step(&z, 5 * MS + k * MS, &in, &out);
		assert_int_equal(latched, k % 4 == 0);
		assert_double_equal(out.omega2_rad_s, 4.0 * (k / 4), 0);
		assert_double_equal(out.domega2_rad_s2, -4.0 * (k / 4), 0);
		assert_int_equal(out.count, (uint32_t)(4 * (k / 4)));
	}
}

/* A late step latches once and keeps the grid: instants 0, 4, 8, 12 ms;
 * steps at 0, 1, 2, 3, 9, 10, 11, 12, 13 ms. */
static void test_zoh_late_step_keeps_grid(void **state)
{
	(void)state;
	static const int t_ms[] = { 0, 1, 2, 3, 9, 10, 11, 12, 13 };
	static const bool want_latch[] = { 1, 0, 0, 0, 1, 0, 0, 1, 0 };
	static const double want[] = { 0, 0, 0, 0, 9, 9, 9, 12, 12 };
	struct ctl_zoh z;
	ctl_zoh_init(&z, 0.004);
	for (size_t i = 0; i < sizeof t_ms / sizeof t_ms[0]; i++) {
		struct ctl_dh_sample in = smp(t_ms[i], 0, 0), out;
		assert_int_equal(ctl_zoh_step(&z, t_ms[i] * MS, &in, &out), want_latch[i]);
		assert_double_equal(out.omega2_rad_s, want[i], 0);
	}
}

static void test_zoh_off_passes_through(void **state)
{
	(void)state;
	struct ctl_zoh z;
	ctl_zoh_init(&z, 0);
	for (int k = 0; k < 10; k++) {
		struct ctl_dh_sample in = smp(k * 1.5, k, 0), out;
		assert_true(ctl_zoh_step(&z, k * MS, &in, &out));
		assert_double_equal(out.omega2_rad_s, k * 1.5, 0);
	}
}

struct line {
	struct ctl_delay d;
	void *mem;
};

static void line_init(struct line *l, double cap_delay_s, double period_s, double delay_s)
{
	size_t cap = ctl_delay_capacity(cap_delay_s, period_s);
	l->mem = malloc(ctl_delay_bytes(cap));
	assert_non_null(l->mem);
	ctl_delay_init(&l->d, cap, l->mem, delay_s);
}

/* delay 2.5 ms at 1 ms: out[k] = in[k - 3]; before that the first value. */
static void test_delay_hand_sequence(void **state)
{
	(void)state;
	struct line l;
	line_init(&l, 0.0025, 0.001, 0.0025);
	for (int k = 0; k < 30; k++) {
		double out = ctl_delay_step(&l.d, k * MS, 100.0 + k);
		assert_double_equal(out, k >= 3 ? 97.0 + k : 100.0, 0);
	}
	/* exactly 3 ms: the sample 3 steps back is due */
	ctl_delay_set(&l.d, 0.003);
	ctl_delay_fill(&l.d, -1);
	for (int k = 100; k < 120; k++) {
		double out = ctl_delay_step(&l.d, k * MS, k);
		assert_double_equal(out, k >= 103 ? k - 3.0 : -1.0, 0);
	}
	free(l.mem);
}

/* For many delays d, the effective delay e of a step input satisfies
 * d <= e < d + P: accurate to within one control period. */
static void test_delay_within_one_period(void **state)
{
	(void)state;
	const double P = 0.001;
	struct line l;
	line_init(&l, 0.1, P, 0);
	for (int i = 0; i <= 200; i++) {
		double d = 0.0004 * i + 0.00001 * (i % 7); /* 0 .. 80 ms, off the grid */
		ctl_delay_set(&l.d, d);
		ctl_delay_fill(&l.d, 0);
		int k_step = 10, k_seen = -1;
		for (int k = 0; k < 200 && k_seen < 0; k++)
			if (ctl_delay_step(&l.d, k * MS, k >= k_step ? 1.0 : 0.0) == 1.0)
				k_seen = k;
		assert_true(k_seen >= 0);
		double e = (k_seen - k_step) * P;
		assert_true(e >= d - 1e-12);
		assert_true(e < d + P);
	}
	free(l.mem);
}

/* Late and early steps: the output is the newest sample stamped <= t - d. */
static void test_delay_uses_time_stamps(void **state)
{
	(void)state;
	struct line l;
	line_init(&l, 0.002, 0.001, 0.002);
	static const int t_ms[] = { 0, 1, 2, 3, 7, 8, 9, 10 };
	static const double want[] = { 0, 0, 0, 1, 3, 3, 7, 8 }; /* value pushed = t in ms */
	for (size_t i = 0; i < sizeof t_ms / sizeof t_ms[0]; i++)
		assert_double_equal(ctl_delay_step(&l.d, t_ms[i] * MS, t_ms[i]), want[i], 0);
	assert_int_equal(l.d.overruns, 0);
	free(l.mem);
}

/* A delay changed live (no fill) is exact from the next step: made longer
 * it reads the older samples the line kept, never the fill value; made
 * shorter it skips ahead. */
static void test_delay_changed_live_reads_history(void **state)
{
	(void)state;
	struct line l;
	line_init(&l, 0.1, 0.001, 0.01);
	for (int k = 0; k < 200; k++) /* value pushed = step index */
		assert_double_equal(ctl_delay_step(&l.d, k * MS, k), k >= 10 ? k - 10.0 : 0.0, 0);
	ctl_delay_set(&l.d, 0.05);
	for (int k = 200; k < 300; k++)
		assert_double_equal(ctl_delay_step(&l.d, k * MS, k), k - 50.0, 0);
	ctl_delay_set(&l.d, 0.1); /* the longest the line was sized for */
	for (int k = 300; k < 400; k++)
		assert_double_equal(ctl_delay_step(&l.d, k * MS, k), k - 100.0, 0);
	ctl_delay_set(&l.d, 0.02);
	for (int k = 400; k < 500; k++)
		assert_double_equal(ctl_delay_step(&l.d, k * MS, k), k - 20.0, 0);
	assert_int_equal(l.d.overruns, 0);
	free(l.mem);
}

/* Pushing faster than the line was sized for drops history (counted) and
 * makes the delay shorter, never longer. */
static void test_delay_overrun_is_counted(void **state)
{
	(void)state;
	struct line l;
	line_init(&l, 0.002, 0.001, 0.002);
	double out = 0;
	for (int k = 0; k < 100; k++) /* 0.1 ms pushes into a line sized for 1 ms */
		out = ctl_delay_step(&l.d, k * MS / 10, k);
	assert_true(l.d.overruns > 0);
	/* the true 2 ms delayed value would be 99 - 20 = 79; shorter delay -> larger */
	assert_true(out > 79);
	assert_true(out <= 99);
	free(l.mem);
}

/* 3 bits over [-1, 6]: q = 1, levels -1..6. */
static void test_quant_levels_and_clipping(void **state)
{
	(void)state;
	struct ctl_quant q;
	ctl_quant_init(&q, true, 3, -1, 6);
	assert_double_equal(q.q, 1.0, 1e-15);
	static const struct {
		double in, out;
		bool clipped;
	} cases[] = {
		{ 2.4, 2, false },  { 2.5, 3, false },   { -0.5, -1, false }, { 0.49, 0, false },
		{ 0, 0, false },    { 6.49, 6, false },  { 6.6, 6, true },    { 100, 6, true },
		{ -1.4, -1, false }, { -1.6, -1, true }, { NAN, 0, true },    { INFINITY, 0, true },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		bool clipped = false;
		double out = ctl_quant_apply(&q, cases[i].in, &clipped);
		assert_double_equal(out, cases[i].out, 1e-12);
		assert_int_equal(clipped, cases[i].clipped);
	}
	/* off: identity */
	struct ctl_quant off;
	ctl_quant_init(&off, false, 8, -1, 1);
	bool c = false;
	assert_double_equal(ctl_quant_apply(&off, 123.456, &c), 123.456, 0);
	assert_false(c);
}

/* 8 bits over [-20, 100] rad/s: steps of exactly q = 120/255, zero exact,
 * at most 256 levels, error <= q/2 inside. */
static void test_quant_8bit_steps(void **state)
{
	(void)state;
	struct ctl_quant q;
	ctl_quant_init(&q, true, 8, -20, 100);
	const double step = 120.0 / 255.0;
	assert_double_equal(q.q, step, 1e-15);
	bool c = false;
	assert_double_equal(ctl_quant_apply(&q, 0, &c), 0, 0);
	assert_double_equal(ctl_quant_apply(&q, 10.0, &c), 21 * step, 1e-12); /* 10/q = 21.25 */
	assert_false(c);
	int levels = 1;
	double prev = ctl_quant_apply(&q, -19.7, &c);
	for (double x = -19.7; x <= 99.8; x += 0.001) {
		double y = ctl_quant_apply(&q, x, &c);
		assert_true(fabs(y - x) <= step / 2 + 1e-12);
		if (y != prev) {
			assert_double_equal(y - prev, step, 1e-9); /* one step at a time, upward */
			levels++;
			prev = y;
		}
	}
	assert_false(c);
	assert_true(levels <= 256);
	assert_true(levels >= 250);
}

static void tm_params(struct ctl_params *p)
{
	ct_params_default(p);
	p->control.period_s = 0.001;
}

struct tm {
	struct ctl_telemetry t;
	void *mem;
};

static void tm_init(struct tm *t, const struct ctl_params *p)
{
	t->mem = calloc(1, ctl_telemetry_bytes(p));
	assert_non_null(t->mem);
	ctl_telemetry_init(&t->t, p, t->mem);
}

/* hold 10 ms -> 3 bits over [-1, 6] -> delay 5 ms, input omega2 = 0.1 k +
 * 0.3: held floor(k / 10) + 0.3, quantised (q = 1) to floor(k / 10), seen
 * 5 steps later: out[k] = floor((k - 5) / 10) for k >= 5, 0 before. */
static void test_downhole_path_composed(void **state)
{
	(void)state;
	struct ctl_params p;
	tm_params(&p);
	p.telemetry.hold = true;
	p.telemetry.hold_period_s = 0.010;
	p.telemetry.omega2_quant = true;
	p.telemetry.omega2_bits = 3;
	p.telemetry.omega2_min_rad_s = -1;
	p.telemetry.omega2_max_rad_s = 6;
	p.telemetry.delay = CTL_DELAY_DIRECT;
	p.telemetry.delay_s = 0.005;
	assert_null(ctl_params_check(&p));
	struct tm t;
	tm_init(&t, &p);
	for (int k = 0; k <= 60; k++) {
		struct ctl_dh_sample in = smp(0.1 * k + 0.3, 0.5, (uint32_t)k);
		struct ctl_dh_out out;
		ctl_telemetry_downhole(&t.t, k * MS, &in, &out);
		double want = k >= 5 ? floor((k - 5) / 10.0) : 0;
		assert_double_equal(out.omega2_rad_s, want, 1e-12);
		assert_double_equal(out.domega2_rad_s2, 0.5, 0); /* not quantised */
		assert_double_equal(out.held.omega2_rad_s, 0.1 * 10 * (k / 10) + 0.3, 1e-12);
		assert_int_equal(out.latched, k % 10 == 0);
	}
	free(t.mem);
}

/* t_d from depth: 3000 m / 5800 m/s = 0.51724 s -> seen 518 steps later. */
static void test_delay_from_depth(void **state)
{
	(void)state;
	struct ctl_params p;
	tm_params(&p);
	p.telemetry.delay = CTL_DELAY_DEPTH;
	assert_double_equal(ctl_params_delay_s(&p.telemetry), 3000.0 / 5800.0, 1e-15);
	struct tm t;
	tm_init(&t, &p);
	int k_seen = -1;
	for (int k = 0; k < 1000 && k_seen < 0; k++) {
		struct ctl_dh_sample in = smp(k >= 100 ? 1.0 : 0.0, 0, (uint32_t)k);
		struct ctl_dh_out out;
		ctl_telemetry_downhole(&t.t, k * MS, &in, &out);
		if (out.omega2_rad_s == 1.0)
			k_seen = k;
	}
	assert_int_equal(k_seen, 100 + 518);
	assert_true(fabs(518e-3 - 3000.0 / 5800.0) < 1e-3);
	free(t.mem);
}

/* Axial path: filled at 50 N, delay 3 ms, then 60 N pushed every step. */
static void test_axial_delay(void **state)
{
	(void)state;
	struct ctl_params p;
	tm_params(&p);
	p.telemetry.axial_delay = CTL_DELAY_DIRECT;
	p.telemetry.axial_delay_s = 0.003;
	struct tm t;
	tm_init(&t, &p);
	ctl_telemetry_axial_fill(&t.t, 50);
	for (int k = 0; k < 10; k++)
		assert_double_equal(ctl_telemetry_axial(&t.t, k * MS, 60), k >= 3 ? 60 : 50, 0);
	/* off: no delay at all */
	p.telemetry.axial_delay = CTL_DELAY_OFF;
	assert_true(ctl_telemetry_configure(&t.t, &p));
	assert_double_equal(ctl_telemetry_axial(&t.t, 10 * MS, 70), 70, 0);
	free(t.mem);
}

/* Everything off: the law sees the sensor as is. */
static void test_all_off_is_identity(void **state)
{
	(void)state;
	struct ctl_params p;
	tm_params(&p);
	struct tm t;
	tm_init(&t, &p);
	for (int k = 0; k < 50; k++) {
		struct ctl_dh_sample in = smp(sin(k), cos(k), (uint32_t)k);
		struct ctl_dh_out out;
		ctl_telemetry_downhole(&t.t, k * MS, &in, &out);
		assert_double_equal(out.omega2_rad_s, sin(k), 0);
		assert_double_equal(out.domega2_rad_s2, cos(k), 0);
		assert_false(out.clipped);
	}
	free(t.mem);
}

/* Delay lines are sized at init for max(max_delay_s, t_d, t_a); a longer
 * delay later is refused and changes nothing. */
static void test_reconfigure_within_capacity(void **state)
{
	(void)state;
	struct ctl_params p;
	tm_params(&p);
	p.telemetry.max_delay_s = 0.5;
	struct tm t;
	tm_init(&t, &p);
	assert_true(t.t.cap >= 500);
	assert_true(t.t.cap < 520);
	struct ctl_params q = p;
	q.telemetry.delay = CTL_DELAY_DIRECT;
	q.telemetry.delay_s = 0.4;
	assert_true(ctl_telemetry_configure(&t.t, &q));
	assert_int_equal(t.t.d_omega2.delay_ns, 400 * MS);
	q.telemetry.delay_s = 0.6;
	assert_false(ctl_telemetry_configure(&t.t, &q));
	assert_int_equal(t.t.d_omega2.delay_ns, 400 * MS);
	free(t.mem);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_zoh_holds_for_T),
		cmocka_unit_test(test_zoh_late_step_keeps_grid),
		cmocka_unit_test(test_zoh_off_passes_through),
		cmocka_unit_test(test_delay_hand_sequence),
		cmocka_unit_test(test_delay_within_one_period),
		cmocka_unit_test(test_delay_uses_time_stamps),
		cmocka_unit_test(test_delay_changed_live_reads_history),
		cmocka_unit_test(test_delay_overrun_is_counted),
		cmocka_unit_test(test_quant_levels_and_clipping),
		cmocka_unit_test(test_quant_8bit_steps),
		cmocka_unit_test(test_downhole_path_composed),
		cmocka_unit_test(test_delay_from_depth),
		cmocka_unit_test(test_axial_delay),
		cmocka_unit_test(test_all_off_is_identity),
		cmocka_unit_test(test_reconfigure_within_capacity),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
