/*
 * test_loadcelld_core.c - loadcelld's pure part on byte-exact CAN frames:
 *  - frame -> record: the default TPDO (int32 LE, mN and uN*m) and a
 *    narrow big-endian / unsigned layout, the start record (STALE, NaN),
 *    h.t_ns the receive time, sample_counter +1 per frame, raw counts;
 *  - the receive filter passes the COB-ID and error frames only, and
 *    frames of other identifiers, too short, 29-bit or RTR are never
 *    records (counted);
 *  - tare: TARING while it runs, the offset is exactly the mean of the N
 *    samples, TARED after; a noisy tare REJECTED with the offsets kept;
 *    a frozen sensor does not feed a running tare;
 *  - over range on tared values, both signs, force and torque, one event
 *    per episode;
 *  - silence: one STALE record at exactly stale_s, none before, once per
 *    silence; the next frame clears it;
 *  - frozen: identical raw values for >= 3 frames spanning stale_s are
 *    flagged from exactly that frame, a change clears it at once, one break
 *    in the run restarts it, and 10^5 frames of a live (noisy) sensor are
 *    never judged frozen;
 *  - cmd tare_seq: the first value of an epoch is a baseline, a change is
 *    one tare request; error frames counted by kind; bus-off or
 *    error-passive flagged in a record at once, cleared by a restarted
 *    error frame or by data frames stale_s after the last bus error.
 */
#include <math.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/can/can_port.h"
#include "drivers/loadcell/loadcelld_core.h"
#include "drivers/loadcell/loadcelld_schema.h"
#include "tests/testutil.h"

#define MS 1000000LL
#define T0 (5 * 1000 * MS) /* an arbitrary monotonic start */

/* |a - b| <= eps, with both values in the failure message */
#define assert_near(a, b, eps) near_(a, b, eps, #a, __FILE__, __LINE__)
static void near_(double a, double b, double eps, const char *what, const char *file, int line)
{
	if (!(fabs(a - b) <= eps))
		fail_msg("%s:%d: %s = %.12g, expected %.12g within %g", file, line, what, a, b, eps);
}

static struct loadcelld_params defaults(void)
{
	struct loadcelld_params p;
	struct cfg_schema s = loadcelld_schema(&p);
	char err[CFG_ERR_MAX];
	if (cfg_defaults(&s, 1, err) < 0)
		fail_msg("%s", err);
	p.tare_at_start = false;
	return p;
}

/* The default layout's frame: force mN and torque uN*m, int32 LE. */
static struct can_frame tpdo(canid_t id, int32_t force_mn, int32_t torque_unm)
{
	struct can_frame f = { .can_id = id, .len = 8 };
	uint32_t a = (uint32_t)force_mn, b = (uint32_t)torque_unm;
	for (int i = 0; i < 4; i++) {
		f.data[i] = (uint8_t)(a >> (8 * i));
		f.data[4 + i] = (uint8_t)(b >> (8 * i));
	}
	return f;
}

static void test_frame_to_record(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	struct lcd_core c;
	unsigned ev = lcd_core_init(&c, &p, T0);
	assert_int_equal(ev, LCD_EV_RECORD);
	assert_int_equal(c.layout.cob_id, 0x182); /* TPDO1 of node 2 */
	assert_int_equal(c.rec.flags, CH_LOADCELL_STALE);
	assert_true(isnan(c.rec.wob_n) && isnan(c.rec.tob_nm));
	assert_int_equal(c.rec.sample_counter, 0);
	assert_int_equal(c.rec.h.t_ns, T0);

	/* 12.345 N = 0x00003039 mN, -0.25 N*m = -250000 uN*m = 0xFFFC2F70 */
	struct can_frame f = { .can_id = 0x182, .len = 8,
			       .data = { 0x39, 0x30, 0x00, 0x00, 0x70, 0x2F, 0xFC, 0xFF } };
	ev = lcd_core_frame(&c, &f, T0 + 3 * MS);
	assert_int_equal(ev, LCD_EV_RECORD | LCD_EV_FIRST_FRAME | LCD_EV_LIVE);
	assert_int_equal(c.rec.raw_force, 12345);
	assert_int_equal(c.rec.raw_torque, -250000);
	assert_near(c.rec.wob_n, 12.345, 1e-12);
	assert_near(c.rec.tob_nm, -0.25, 1e-12);
	assert_int_equal(c.rec.sample_counter, 1);
	assert_int_equal(c.rec.flags, 0);
	assert_int_equal(c.rec.h.t_ns, T0 + 3 * MS);
	f.data[0] = 0x3A;
	assert_int_equal(lcd_core_frame(&c, &f, T0 + 4 * MS), LCD_EV_RECORD);
	assert_int_equal(c.rec.raw_force, 12346);
	assert_int_equal(c.rec.sample_counter, 2);
	assert_int_equal(c.n.frames, 2);
}

static void test_narrow_layout(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	/* force: int16 big-endian at byte 2, 0.01 N; torque: uint24 LE at 5, 1e-4 N*m */
	p.cob_id = 0x2A5;
	p.force_offset = 2, p.force_bytes = 2, p.force_signed = true, p.force_big_endian = true;
	p.force_lsb_n = 0.01;
	p.torque_offset = 5, p.torque_bytes = 3, p.torque_signed = false;
	p.torque_big_endian = false, p.torque_lsb_nm = 1e-4;
	assert_null(loadcelld_params_check(&p));
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	assert_int_equal(c.layout.cob_id, 0x2A5);
	/* force 0xFF38 = -200 -> -2 N; torque 0xA08601 LE = 0x0186A0 = 100000 -> 10 N*m */
	struct can_frame f = { .can_id = 0x2A5, .len = 8,
			       .data = { 0xEE, 0xEE, 0xFF, 0x38, 0xEE, 0xA0, 0x86, 0x01 } };
	assert_true(lcd_core_frame(&c, &f, T0 + MS) & LCD_EV_RECORD);
	assert_int_equal(c.rec.raw_force, -200);
	assert_int_equal(c.rec.raw_torque, 100000);
	assert_near(c.rec.wob_n, -2.0, 1e-12);
	assert_near(c.rec.tob_nm, 10.0, 1e-12);
	/* 8 bytes needed: a 7-byte frame of our id is garbage */
	f.len = 7;
	assert_int_equal(lcd_core_frame(&c, &f, T0 + 2 * MS), LCD_EV_GARBAGE);
	assert_int_equal(c.n.short_frames, 1);
	assert_int_equal(c.rec.sample_counter, 1);
}

static void test_filter_and_foreign_frames(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	struct can_port port = { .fd = -1, .nfilters = 1, .err_mask = CAN_ERR_MASK };
	lcd_core_filter(&c.layout, &port.filters[0]);

	struct can_frame ours = tpdo(0x182, 1000, 2000);
	struct can_frame other = tpdo(0x183, 1000, 2000);
	struct can_frame eff = tpdo(0x182 | CAN_EFF_FLAG, 1000, 2000);
	struct can_frame rtr = { .can_id = 0x182 | CAN_RTR_FLAG, .len = 0 };
	struct can_frame err;
	can_error_frame(&err, CANE_BUS_OFF);
	assert_true(can_port_accepts(&port, &ours));
	assert_false(can_port_accepts(&port, &other));
	assert_false(can_port_accepts(&port, &eff));
	assert_false(can_port_accepts(&port, &rtr));
	assert_true(can_port_accepts(&port, &err));

	/* what reaches the core without the filter is still never a record */
	assert_int_equal(lcd_core_frame(&c, &other, T0 + MS), 0);
	assert_int_equal(lcd_core_frame(&c, &eff, T0 + MS), 0);
	assert_int_equal(lcd_core_frame(&c, &rtr, T0 + MS), 0);
	assert_int_equal(c.n.other_frames, 3);
	struct can_frame short_f = ours;
	short_f.len = 4;
	assert_int_equal(lcd_core_frame(&c, &short_f, T0 + MS), LCD_EV_GARBAGE);
	assert_int_equal(c.n.frames, 0);
	assert_int_equal(c.rec.sample_counter, 0);
	assert_true(lcd_core_frame(&c, &ours, T0 + 2 * MS) & LCD_EV_RECORD);
	assert_int_equal(c.rec.sample_counter, 1);
}

static void test_error_frames(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	struct can_frame e;
	/* bus-off: a record at once, flagged (rtloop trips on it) */
	can_error_frame(&e, CANE_BUS_OFF);
	assert_int_equal(lcd_core_frame(&c, &e, T0 + MS), LCD_EV_ERROR_FRAME | LCD_EV_RECORD);
	assert_int_equal(c.last_error_bits, CANE_BUS_OFF);
	assert_int_equal(c.rec.flags, CH_LOADCELL_STALE | CH_LOADCELL_BUS_OFF);
	assert_int_equal(c.rec.h.t_ns, T0 + MS);
	assert_int_equal(c.rec.sample_counter, 0); /* no sample: the start record's values */
	/* no change, no record */
	can_error_frame(&e, CANE_ERROR_PASSIVE | CANE_WARNING);
	assert_int_equal(lcd_core_frame(&c, &e, T0 + 2 * MS), LCD_EV_ERROR_FRAME);
	can_error_frame(&e, CANE_PROTOCOL);
	assert_int_equal(lcd_core_frame(&c, &e, T0 + 2 * MS), LCD_EV_ERROR_FRAME);
	assert_int_equal(c.n.error_frames, 3);
	assert_int_equal(c.n.bus_off, 1);
	assert_int_equal(c.n.error_passive, 1);
	assert_int_equal(c.n.frames, 0);
	/* restarted: cleared at once */
	can_error_frame(&e, CANE_RESTARTED);
	assert_int_equal(lcd_core_frame(&c, &e, T0 + 3 * MS),
			 LCD_EV_ERROR_FRAME | LCD_EV_RECORD | LCD_EV_BUS_OK);
	assert_int_equal(c.rec.flags, CH_LOADCELL_STALE);
	/* error-passive, then data frames: flagged until stale_s after the
	 * last bus error */
	can_error_frame(&e, CANE_ERROR_PASSIVE);
	const int64_t t_err = T0 + 4 * MS;
	assert_int_equal(lcd_core_frame(&c, &e, t_err), LCD_EV_ERROR_FRAME | LCD_EV_RECORD);
	const int64_t stale_ns = llround(p.stale_s * 1e9);
	int i = 0, cleared = 0;
	for (int64_t t = t_err + MS; t < t_err + 2 * stale_ns; t += MS, i++) {
		struct can_frame f = tpdo(0x182, 1000 + i, 2000 - i);
		unsigned ev = lcd_core_frame(&c, &f, t);
		assert_true(ev & LCD_EV_RECORD);
		assert_int_equal(!!(c.rec.flags & CH_LOADCELL_BUS_OFF), t - t_err < stale_ns);
		cleared += !!(ev & LCD_EV_BUS_OK); /* said once, at the frame that cleared it */
	}
	assert_int_equal(cleared, 1);
	assert_int_equal(c.n.error_passive, 2);
}

static void test_tare_accepted_then_rejected(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	p.tare_at_start = true;
	p.tare_samples = 4;
	p.tare_max_sigma_n = 0.5;
	p.tare_max_sigma_nm = 0.005;
	struct lcd_core c;
	assert_int_equal(lcd_core_init(&c, &p, T0), LCD_EV_RECORD | LCD_EV_TARE_STARTED);
	assert_int_equal(c.rec.flags, CH_LOADCELL_STALE | CH_LOADCELL_TARING);
	const int32_t f_mn[4] = { 1000, 1002, 998, 1004 };  /* mean 1.001 N */
	const int32_t t_unm[4] = { -500, -700, -600, -600 }; /* mean -600 uN*m */
	int64_t t = T0;
	for (int i = 0; i < 3; i++) {
		unsigned ev = lcd_core_frame(&c, &(struct can_frame){ 0 }, t); /* id 0: not ours */
		assert_int_equal(ev, 0);
		struct can_frame f = tpdo(0x182, f_mn[i], t_unm[i]);
		ev = lcd_core_frame(&c, &f, t += MS);
		assert_false(ev & LCD_EV_TARE_DONE);
		assert_int_equal(c.rec.flags, CH_LOADCELL_TARING);
		/* a tare in progress does not change the published values */
		assert_near(c.rec.wob_n, f_mn[i] * 1e-3, 1e-12);
	}
	struct can_frame f = tpdo(0x182, f_mn[3], t_unm[3]);
	unsigned ev = lcd_core_frame(&c, &f, t += MS);
	assert_true(ev & LCD_EV_TARE_DONE);
	assert_int_equal(c.rec.flags, CH_LOADCELL_TARED);
	assert_near(c.tare.off_force_n, 1.001, 1e-12);
	assert_near(c.tare.off_torque_nm, -600e-6, 1e-15);
	assert_near(c.rec.wob_n, 1.004 - 1.001, 1e-12);
	f = tpdo(0x182, 51001, 99400); /* 50 N, 0.1 N*m on the tared cell */
	lcd_core_frame(&c, &f, t += MS);
	assert_near(c.rec.wob_n, 50.0, 1e-12);
	assert_near(c.rec.tob_nm, 0.1, 1e-12);

	/* a noisy tare (force std 2.6 N > 0.5 N): rejected, offsets kept */
	assert_int_equal(lcd_core_tare_request(&c), LCD_EV_TARE_STARTED);
	const int32_t noisy[4] = { 5000, 1000, 8000, 2000 };
	for (int i = 0; i < 4; i++) {
		f = tpdo(0x182, noisy[i], -600);
		ev = lcd_core_frame(&c, &f, t += MS);
		if (i < 3)
			assert_int_equal(c.rec.flags, CH_LOADCELL_TARED | CH_LOADCELL_TARING);
	}
	assert_true(ev & LCD_EV_TARE_REJECTED);
	assert_true(c.tare.last_std_force_n > 0.5);
	assert_int_equal(c.rec.flags, CH_LOADCELL_TARED | CH_LOADCELL_TARE_REJECTED);
	assert_near(c.tare.off_force_n, 1.001, 1e-12);
	assert_near(c.rec.wob_n, 2.0 - 1.001, 1e-12);
	/* the torque alone too noisy rejects as well */
	lcd_core_tare_request(&c);
	assert_int_equal(c.rec.flags & CH_LOADCELL_TARE_REJECTED, CH_LOADCELL_TARE_REJECTED);
	const int32_t tnoisy[4] = { 0, 20000, -20000, 0 }; /* std 0.016 N*m */
	for (int i = 0; i < 4; i++) {
		f = tpdo(0x182, 1001, tnoisy[i]);
		ev = lcd_core_frame(&c, &f, t += MS);
		if (i == 0) /* a new attempt clears the old verdict */
			assert_int_equal(c.rec.flags, CH_LOADCELL_TARED | CH_LOADCELL_TARING);
	}
	assert_true(ev & LCD_EV_TARE_REJECTED);
	assert_int_equal(c.n.tares_done, 1);
	assert_int_equal(c.n.tares_rejected, 2);
	/* a quiet one again: new offsets */
	lcd_core_tare_request(&c);
	for (int i = 0; i < 4; i++) {
		f = tpdo(0x182, 2000, 1000);
		ev = lcd_core_frame(&c, &f, t += MS);
	}
	assert_true(ev & LCD_EV_TARE_DONE);
	assert_int_equal(c.rec.flags, CH_LOADCELL_TARED);
	assert_near(c.rec.wob_n, 0.0, 1e-12);
}

static void test_over_range(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	p.wob_max_n = 5;
	p.tob_max_nm = 0.5;
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	int64_t t = T0;
	struct { int32_t f, tq; unsigned ev; bool over; } steps[] = {
		{ 4999, 0, 0, false },
		{ 5001, 0, LCD_EV_OVER_BEGIN, true },
		{ 7000, 0, 0, true }, /* the same episode: no second event */
		{ 5000, 0, LCD_EV_OVER_END, false }, /* |5 N| is not beyond 5 N */
		{ -5001, 0, LCD_EV_OVER_BEGIN, true },
		{ 0, 0, LCD_EV_OVER_END, false },
		{ 0, -500001, LCD_EV_OVER_BEGIN, true },
		{ 0, 499999, LCD_EV_OVER_END, false },
	};
	for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
		struct can_frame f = tpdo(0x182, steps[i].f, steps[i].tq);
		unsigned ev = lcd_core_frame(&c, &f, t += MS);
		assert_int_equal(ev & (LCD_EV_OVER_BEGIN | LCD_EV_OVER_END), steps[i].ev);
		assert_int_equal(!!(c.rec.flags & CH_LOADCELL_OVER_RANGE), steps[i].over);
	}
	assert_int_equal(c.n.over_range_episodes, 3);

	/* judged on the tared value: an offset of 4 N tared away */
	p.tare_at_start = true;
	p.tare_samples = 2;
	lcd_core_init(&c, &p, T0);
	for (int i = 0; i < 2; i++) {
		struct can_frame f = tpdo(0x182, 4000, 0);
		lcd_core_frame(&c, &f, t += MS);
	}
	struct can_frame f = tpdo(0x182, 8999, 0); /* 4.999 N tared */
	lcd_core_frame(&c, &f, t += MS);
	assert_int_equal(c.rec.flags, CH_LOADCELL_TARED);
	f = tpdo(0x182, 9001, 0);
	assert_true(lcd_core_frame(&c, &f, t += MS) & LCD_EV_OVER_BEGIN);
}

static void test_silence(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults(); /* stale_s 0.01 */
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	/* before any frame the start record already says STALE: no second one */
	assert_int_equal(lcd_core_tick(&c, T0 + 50 * MS), 0);
	struct can_frame f = tpdo(0x182, 100, 200);
	int64_t last = T0 + 60 * MS;
	lcd_core_frame(&c, &f, last);
	assert_int_equal(c.rec.flags, 0);
	assert_int_equal(lcd_core_tick(&c, last + 10 * MS - 1), 0);
	assert_int_equal(lcd_core_tick(&c, last + 10 * MS), LCD_EV_SILENT | LCD_EV_RECORD);
	assert_int_equal(c.rec.flags, CH_LOADCELL_STALE);
	assert_int_equal(c.rec.h.t_ns, last + 10 * MS);
	assert_int_equal(c.rec.sample_counter, 1); /* not a frame */
	assert_int_equal(c.rec.raw_force, 100);    /* the last values */
	assert_int_equal(lcd_core_tick(&c, last + 500 * MS), 0); /* once per silence */
	f = tpdo(0x182, 101, 200);
	assert_int_equal(lcd_core_frame(&c, &f, last + 600 * MS), LCD_EV_RECORD | LCD_EV_LIVE);
	assert_int_equal(c.rec.flags, 0);
	assert_int_equal(c.rec.sample_counter, 2);
	assert_int_equal(c.watch.episode_start_ns, last);
	assert_int_equal(lcd_core_tick(&c, last + 610 * MS), LCD_EV_SILENT | LCD_EV_RECORD);
	assert_int_equal(c.n.silent_episodes, 2);
}

static void test_frozen(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults(); /* stale_s 0.01, 1 kHz */
	p.tare_samples = 5;
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	int64_t t = T0;
	struct can_frame f = tpdo(0x182, 30000, 40000);
	/* frames at 0..9 ms span 9 ms: live */
	for (int i = 0; i < 10; i++) {
		unsigned ev = lcd_core_frame(&c, &f, t + i * MS);
		assert_false(ev & LCD_EV_FROZEN);
		assert_int_equal(c.rec.flags & CH_LOADCELL_STALE, 0);
	}
	/* the 11th identical frame, 10 ms after the first: frozen */
	unsigned ev = lcd_core_frame(&c, &f, t + 10 * MS);
	assert_true(ev & LCD_EV_FROZEN);
	assert_true(ev & LCD_EV_RECORD);
	assert_int_equal(c.rec.flags, CH_LOADCELL_STALE);
	assert_int_equal(c.rec.sample_counter, 11);
	assert_int_equal(c.watch.episode_start_ns, t);
	/* a tare asked while frozen waits for live samples */
	lcd_core_tare_request(&c);
	for (int i = 11; i < 30; i++) {
		ev = lcd_core_frame(&c, &f, t + i * MS);
		assert_false(ev & (LCD_EV_FROZEN | LCD_EV_TARE_DONE));
		assert_int_equal(c.rec.flags, CH_LOADCELL_STALE | CH_LOADCELL_TARING);
	}
	assert_int_equal(c.n.frozen_episodes, 1);
	/* a new reading: live at once (and it is the tare's first sample) */
	f = tpdo(0x182, 30001, 40000);
	ev = lcd_core_frame(&c, &f, t + 30 * MS);
	assert_true(ev & LCD_EV_LIVE);
	assert_int_equal(c.rec.flags, CH_LOADCELL_TARING);
	assert_int_equal(c.tare.n, 1);

	/* a run broken by one different frame restarts: 9 + 1 + 9 frames */
	lcd_core_init(&c, &p, T0);
	struct can_frame a = tpdo(0x182, 1, 1), b = tpdo(0x182, 2, 1);
	for (int i = 0; i < 19; i++) {
		ev = lcd_core_frame(&c, i == 9 ? &b : &a, t + i * MS);
		assert_false(ev & LCD_EV_FROZEN);
	}
	/* only the force repeating is not frozen: both values must be identical */
	lcd_core_init(&c, &p, T0);
	for (int i = 0; i < 40; i++) {
		struct can_frame g = tpdo(0x182, 7, i);
		assert_false(lcd_core_frame(&c, &g, t + i * MS) & LCD_EV_FROZEN);
	}
	/* at least 3 frames: two frames stale_s apart are not a run */
	lcd_core_init(&c, &p, T0);
	assert_false(lcd_core_frame(&c, &a, t) & LCD_EV_FROZEN);
	assert_false(lcd_core_frame(&c, &a, t + 20 * MS) & LCD_EV_FROZEN);
	assert_true(lcd_core_frame(&c, &a, t + 21 * MS) & LCD_EV_FROZEN);
}

static void test_live_noise_never_frozen(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	uint64_t x = 0x9E3779B97F4A7C15ull; /* xorshift64, seeded */
	for (int i = 0; i < 100000; i++) {
		x ^= x << 13, x ^= x >> 7, x ^= x << 17;
		/* +-3 counts of noise on each value: the weakest a bridge shows */
		int32_t nf = (int32_t)(x % 7) - 3, nt = (int32_t)((x >> 32) % 7) - 3;
		struct can_frame f = tpdo(0x182, 50000 + nf, 80000 + nt);
		unsigned ev = lcd_core_frame(&c, &f, T0 + i * MS);
		assert_false(ev & LCD_EV_FROZEN);
	}
	assert_int_equal(c.n.frozen_episodes, 0);
	assert_int_equal(c.rec.sample_counter, 100000);
}

static void test_cmd_tare_seq(void **state)
{
	(void)state;
	struct loadcelld_params p = defaults();
	struct lcd_core c;
	lcd_core_init(&c, &p, T0);
	assert_int_equal(lcd_core_cmd(&c, 1, 7), LCD_EV_CMD_BASELINE);
	assert_int_equal(lcd_core_cmd(&c, 1, 7), 0);
	assert_int_equal(c.tare.state, LC_TARE_NONE);
	assert_int_equal(lcd_core_cmd(&c, 1, 8), LCD_EV_TARE_STARTED);
	assert_int_equal(c.tare.state, LC_TARE_RUNNING);
	assert_int_equal(lcd_core_cmd(&c, 1, 8), 0);
	assert_int_equal(lcd_core_cmd(&c, 1, 3), LCD_EV_TARE_STARTED); /* any change */
	/* rtloop restarted: its first value is a baseline, not a request */
	lcd_core_init(&c, &p, T0);
	lcd_core_cmd(&c, 1, 9);
	assert_int_equal(lcd_core_cmd(&c, 2, 0), LCD_EV_CMD_BASELINE);
	assert_int_equal(c.tare.state, LC_TARE_NONE);
	lcd_core_cmd_forget(&c); /* a new segment */
	assert_int_equal(lcd_core_cmd(&c, 2, 5), LCD_EV_CMD_BASELINE);
	assert_int_equal(lcd_core_cmd(&c, 2, 6), LCD_EV_TARE_STARTED);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_frame_to_record),
		cmocka_unit_test(test_narrow_layout),
		cmocka_unit_test(test_filter_and_foreign_frames),
		cmocka_unit_test(test_error_frames),
		cmocka_unit_test(test_tare_accepted_then_rejected),
		cmocka_unit_test(test_over_range),
		cmocka_unit_test(test_silence),
		cmocka_unit_test(test_frozen),
		cmocka_unit_test(test_live_noise_never_frozen),
		cmocka_unit_test(test_cmd_tare_seq),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
