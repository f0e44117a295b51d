/*
 * test_emu_xbee.c - the emulated down-hole sensor's frames (tools/rigsim/
 * emu_xbee.h) read back by xbeed's own parser and decoders: every frame
 * type in both API modes decodes to the sample that was queued; each
 * injected fault lands in exactly one parser counter and never costs a
 * good frame; garbage never holds a delimiter; the line drains at the baud
 * rate.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "drivers/xbee/downhole.h"
#include "drivers/xbee/xbee_frame.h"
#include "drivers/xbee/xbee_rx.h"
#include "rtloop/cfg.h"
#include "tests/testutil.h"
#include "tools/rigsim/emu_xbee.h"

struct got {
	size_t n;
	struct dh_sample s[4096];
	int rssi[4096];
	uint8_t api[4096];
	size_t bad_rx, bad_payload;
};

static void on_frame(void *arg, const struct xb_frame *f)
{
	struct got *g = arg;
	struct xb_rx rx;
	if (xb_rx_decode(f, &rx) != XB_RX_OK) {
		g->bad_rx++;
		return;
	}
	if (g->n == 4096 || dh_decode(rx.data, rx.len, &g->s[g->n]) < 0) {
		g->bad_payload++;
		return;
	}
	g->rssi[g->n] = rx.has_rssi ? rx.rssi_dbm : 1;
	g->api[g->n++] = rx.api_id;
}

static void params(struct emu_params *p)
{
	struct cfg_schema s = emu_schema(p);
	char err[CFG_ERR_MAX];
	assert_int_equal(cfg_defaults(&s, 1, err), 0);
}

/* Drains the whole queue into the parser, in chunks of `chunk` bytes. */
static void drain(struct emu_xbee *x, struct xb_parser *ps, struct got *g, size_t chunk)
{
	const uint8_t *p;
	size_t n;
	while ((n = emu_xbee_peek(x, &p, chunk)) > 0) {
		xb_parser_feed(ps, p, n, on_frame, g);
		emu_xbee_sent(x, n);
	}
}

static struct got g;

static void test_every_type_and_mode_round_trips(void **state)
{
	(void)state;
	for (int mode = 1; mode <= 2; mode++)
		for (int type = 0; type < 4; type++) {
			struct emu_params p;
			params(&p);
			p.xbee_api_mode = mode;
			p.xbee_frame_type = type;
			p.xbee_rssi_dbm = -57;
			static struct emu_xbee x;
			emu_xbee_init(&x, &p);
			struct xb_parser ps;
			xb_parser_init(&ps, mode);
			memset(&g, 0, sizeof g);
			for (int i = 0; i < 200; i++) {
				/* values that need escapes in mode 2, and both signs */
				double w = (i % 2 ? -1 : 1) * 0.01 * (i * 37 % 3000);
				emu_xbee_sample(&x, w, 0.1 * (i - 100));
				drain(&x, &ps, &g, (size_t)(1 + i % 7));
			}
			assert_int_equal(g.n, 200);
			assert_int_equal(ps.c.frames_ok, 200);
			assert_int_equal(ps.c.bytes_discarded, 0);
			for (int i = 0; i < 200; i++) {
				double w = (i % 2 ? -1 : 1) * 0.01 * (i * 37 % 3000);
				assert_int_equal(g.s[i].counter, (uint32_t)i);
				assert_true(fabs(g.s[i].omega2_rad_s - w) <= DH_OMEGA2_LSB / 2 + 1e-12);
				assert_true(fabs(g.s[i].domega2_rad_s2 - 0.1 * (i - 100)) <=
					    DH_DOMEGA2_LSB / 2 + 1e-12);
				assert_int_equal(g.api[i], emu_frame_types[type]);
				assert_int_equal(g.rssi[i], type >= 2 ? -57 : 1);
				assert_true(fabs(g.s[i].battery_v - 3.7) < 1e-3);
			}
		}
}

/* Faults at high rates: each lands in its counter; good frames all arrive. */
static void check_faults(int mode)
{
	struct emu_params p;
	params(&p);
	p.xbee_api_mode = mode;
	p.fault_garbage_p = 0.15;
	p.fault_checksum_p = 0.15;
	p.fault_truncate_p = 0.15;
	p.fault_drop_p = 0.15;
	p.fault_seed = 7 + mode;
	static struct emu_xbee x;
	emu_xbee_init(&x, &p);
	struct xb_parser ps;
	xb_parser_init(&ps, mode);
	memset(&g, 0, sizeof g);
	const int N = 3000;
	for (int i = 0; i < N; i++) {
		emu_xbee_sample(&x, 1.0, 0);
		drain(&x, &ps, &g, 5);
	}
	/* the last frame may be a truncated one still waiting for a delimiter */
	emu_xbee_sample(&x, 1.0, 0);
	drain(&x, &ps, &g, 5);
	const struct emu_xbee_counts *c = &x.n;
	print_message("mode %d: %llu good, %llu garbage (%llu B), %llu checksum, %llu truncated, "
		      "%llu dropped\n",
		      mode, (unsigned long long)c->frames, (unsigned long long)c->garbage_bursts,
		      (unsigned long long)c->garbage_bytes, (unsigned long long)c->bad_checksums,
		      (unsigned long long)c->truncated, (unsigned long long)c->dropped);
	assert_true(c->garbage_bursts > 300 && c->bad_checksums > 300 && c->dropped > 300);
	assert_int_equal(c->samples, N + 1);
	assert_int_equal(c->frames + c->bad_checksums + c->truncated + c->dropped, N + 1);
	assert_int_equal(ps.c.frames_ok, c->frames);
	assert_int_equal(g.n, c->frames);
	assert_int_equal(g.bad_rx + g.bad_payload, 0);
	if (mode == 2) {
		assert_int_equal(ps.c.checksum_errors, c->bad_checksums);
		assert_int_equal(ps.c.length_errors, 0);
		assert_int_equal(ps.c.escape_errors, 0);
		assert_int_equal(ps.c.aborted_frames, c->truncated);
	} else {
		/* a data 0x7E inside a rejected frame is rescanned as a possible
		 * start (emu_xbee.h): at least one error per injected fault */
		uint64_t errs = ps.c.checksum_errors + ps.c.length_errors;
		print_message("mode 1: %llu checksum + length errors for %llu faults\n",
			      (unsigned long long)errs,
			      (unsigned long long)(c->bad_checksums + c->truncated));
		assert_true(errs >= c->bad_checksums + c->truncated);
		assert_true(errs <= 2 * (c->bad_checksums + c->truncated));
	}
	assert_true(ps.c.bytes_discarded >= c->garbage_bytes);
	/* the counters arrive in order with the gaps of the lost frames */
	uint64_t missed = 0;
	for (size_t i = 1; i < g.n; i++) {
		assert_true(g.s[i].counter > g.s[i - 1].counter);
		missed += g.s[i].counter - g.s[i - 1].counter - 1;
	}
	missed += g.s[0].counter;
	missed += N - g.s[g.n - 1].counter; /* lost at the end */
	assert_int_equal(missed, c->bad_checksums + c->truncated + c->dropped);
}

static void test_faults_mode2_each_in_its_counter(void **state)
{
	(void)state;
	check_faults(2);
}

static void test_faults_mode1_each_in_its_counter(void **state)
{
	(void)state;
	check_faults(1);
}

static void test_garbage_never_holds_a_delimiter(void **state)
{
	(void)state;
	struct emu_params p;
	params(&p);
	p.fault_garbage_p = 1;
	p.fault_garbage_max = 200;
	static struct emu_xbee x;
	emu_xbee_init(&x, &p);
	for (int i = 0; i < 100; i++) {
		emu_xbee_sample(&x, 0, 0);
		/* the burst is everything before this frame's delimiter */
		const uint8_t *q;
		size_t n = emu_xbee_peek(&x, &q, SIZE_MAX);
		size_t k = 0;
		while (k < n && q[k] != XB_DELIM)
			k++;
		assert_true(k >= 1 && k <= 200);
		emu_xbee_flush(&x);
	}
	assert_int_equal(x.n.garbage_bursts, 100);
}

static void test_line_drains_at_the_baud_rate(void **state)
{
	(void)state;
	struct emu_params p;
	params(&p);
	p.xbee_baud = 9600; /* 960 bytes/s: a 28-byte frame takes 29 ms */
	static struct emu_xbee x;
	emu_xbee_init(&x, &p);
	for (int i = 0; i < 10; i++)
		emu_xbee_sample(&x, 0, 0);
	size_t queued = x.qlen, sent = 0;
	int ms = 0;
	while (x.qlen > 0) {
		size_t due = emu_xbee_due(&x, 1000000);
		const uint8_t *q;
		while (due > 0) {
			size_t n = emu_xbee_peek(&x, &q, due);
			emu_xbee_sent(&x, n);
			due -= n;
			sent += n;
		}
		ms++;
	}
	assert_int_equal(sent, queued);
	double expect_ms = (double)queued / 960.0 * 1e3;
	print_message("%zu bytes at 9600 baud: %d ms (expected %.1f)\n", queued, ms, expect_ms);
	assert_true(fabs(ms - expect_ms) <= 2);
	/* an idle line saves no credit: a frame queued after a second of
	 * silence still takes its 29 ms */
	size_t due = emu_xbee_due(&x, 1000000000);
	assert_int_equal(due, 0);
	emu_xbee_sample(&x, 0, 0);
	assert_int_equal(emu_xbee_due(&x, 0), 0);
	assert_int_equal(emu_xbee_due(&x, 10000000), 9); /* 10 ms: 9.6 bytes */
}

static void test_queue_overflow_counted(void **state)
{
	(void)state;
	struct emu_params p;
	params(&p);
	static struct emu_xbee x;
	emu_xbee_init(&x, &p);
	for (int i = 0; i < 1000; i++)
		emu_xbee_sample(&x, 0, 0);
	assert_true(x.n.overflows > 0);
	assert_int_equal(x.n.frames + x.n.overflows, 1000);
	assert_true(x.qlen <= EMU_XBEE_QUEUE);
	assert_int_equal(x.counter, 1000);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_type_and_mode_round_trips),
		cmocka_unit_test(test_faults_mode2_each_in_its_counter),
		cmocka_unit_test(test_faults_mode1_each_in_its_counter),
		cmocka_unit_test(test_garbage_never_holds_a_delimiter),
		cmocka_unit_test(test_line_drains_at_the_baud_rate),
		cmocka_unit_test(test_queue_overflow_counted),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
