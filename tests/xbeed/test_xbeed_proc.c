/*
 * test_xbeed_proc.c - the xbeed daemon as a child process, on a pty that
 * stands in for the XBee's USB serial adapter (a symlink in a temporary
 * directory names its slave, as xbeed.device names /dev/ttyUSB0), read
 * back from its `xbee` channel on a bus instance of the test's own: its
 * data path and its device (the fixture: xbeed_proc_fx.h; its service
 * side, sd_notify, memory locking and configuration, is
 * test_xbeed_proc_service.c):
 *  - every sample written arrives, in order, with its values (within half
 *    an LSB), its frame type and RSSI, a receive time between the write and
 *    the read, and counters that only grow;
 *  - garbage, a bad checksum, a truncated frame (API mode 2: the next
 *    delimiter aborts it), samples the sensor never sent, an unknown frame
 *    type and a foreign payload land each in its own counter, exactly, and
 *    no good frame is lost;
 *  - no sample for xbeed.no_data_s: one NO_DATA record with the last values,
 *    and the heartbeat keeps advancing;
 *  - the adapter unplugged (master closed, symlink removed): one DEVICE_LOST
 *    record, device_losses 1, xbeed stays up; a new pty at the same path and
 *    samples flow again without a gap being counted; a device missing at
 *    start is waited for;
 *  - SIGTERM: exit 0, the segment left for its readers.
 * Timing is only bounded generously (a shared 2-core machine). Every test
 * removes its files, its child and its segment.
 */
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "drivers/xbee/xbee_frame.h"
#include "drivers/xbee/xbee_rx.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tests/testutil.h"
#include "tests/xbeed/xbeed_proc_fx.h"
#include "tests/xbeed/xbeed_testlib.h"

static const uint8_t types[] = { XB_RX_ZIGBEE, XB_RX_EXPLICIT, XB_RX_64, XB_RX_16 };

/* Records only ever increase their counters. */
static void assert_counters_grow(const struct ch_xbee_rec *a, const struct ch_xbee_rec *b)
{
	assert_true(b->frames_ok >= a->frames_ok);
	assert_true(b->checksum_errors >= a->checksum_errors);
	assert_true(b->length_errors >= a->length_errors);
	assert_true(b->unknown_frames >= a->unknown_frames);
	assert_true(b->payload_errors >= a->payload_errors);
	assert_true(b->bytes_discarded >= a->bytes_discarded);
	assert_true(b->samples_missed >= a->samples_missed);
	assert_true(b->frames_aborted >= a->frames_aborted);
	assert_true(b->escape_errors >= a->escape_errors);
	assert_true(b->device_losses >= a->device_losses);
	assert_true(b->h.seq > a->h.seq);
	assert_true(b->h.t_ns >= a->h.t_ns);
}

static void test_samples_errors_no_data_and_stop(void **state)
{
	(void)state;
	pty_plug();
	start_xbeed();
	assert_true(log_has("waiting for samples", WAIT_MS));

	/* 300 samples in bursts of 30, every frame type */
	static struct xbt_stream s;
	struct ch_xbee_rec rec, prev;
	const uint32_t c0 = 0xFFFFFF00u; /* crosses the counter's wrap */
	uint32_t c = c0;
	for (int burst = 0; burst < 10; burst++) {
		s.n = 0;
		for (int i = 0; i < 30; i++, c++)
			xbt_put_sample(&s, 2, types[c % 4], c);
		int64_t t_write = bus_now_ns();
		send_stream(&s);
		for (uint32_t k = c - 30; k != c; k++) {
			next_sample(&rec, k == c0 ? NULL : &prev);
			xbt_assert_sample(&rec, k, types[k % 4]);
			assert_true(rec.h.t_ns >= t_write && rec.h.t_ns <= bus_now_ns());
			assert_int_equal(rec.frames_ok, (uint64_t)(k - c0) + 1);
			assert_int_equal(rec.samples_missed, 0);
			assert_int_equal(rec.bytes_discarded, 0);
			if (k != c0)
				assert_counters_grow(&prev, &rec);
			prev = rec;
		}
	}
	const uint64_t ok0 = prev.frames_ok;

	/* every kind of damage, each between good samples */
	s.n = 0;
	static const uint8_t garbage[50] = { 0x00, 0x55, 0xAA, 0x13, 0x11, 0xFF }; /* no 0x7E */
	xbt_put(&s, garbage, sizeof garbage);
	xbt_put_sample(&s, 2, XB_RX_64, c++);              /* good */
	size_t bad_at = s.n;
	xbt_put_sample(&s, 2, XB_RX_64, c++);              /* bad checksum: lost */
	xbt_corrupt_last(&s);
	size_t bad_bytes = xbt_unescaped_len(s.b + bad_at, s.n - bad_at);
	xbt_put_sample(&s, 2, XB_RX_16, c++);              /* good */
	size_t cut_at = s.n;
	xbt_put_sample(&s, 2, XB_RX_ZIGBEE, c++);          /* truncated: lost */
	size_t cut = (s.n - cut_at) / 2;
	if (s.b[cut_at + cut - 1] == XB_ESC)
		cut++;
	s.n = cut_at + cut;
	size_t cut_bytes = xbt_unescaped_len(s.b + cut_at, cut);
	xbt_put_sample(&s, 2, XB_RX_EXPLICIT, c++);        /* good */
	c += 3;                                           /* three never sent */
	xbt_put_sample(&s, 2, XB_RX_16, c++);              /* good */
	uint8_t wire[XB_MAX_WIRE];
	xbt_put(&s, wire, xb_frame_encode(2, 0x8A, (const uint8_t[]){ 0x00 }, 1, wire, sizeof wire));
	xbt_put_rx(&s, 2, XB_RX_64, (const uint8_t *)"not ours", 8);
	const uint32_t last = c;
	xbt_put_sample(&s, 2, XB_RX_64, c++);              /* good, carries every count */
	send_stream(&s);
	const uint32_t want[] = { last - 9, last - 7, last - 5, last - 1, last };
	const uint8_t want_type[] = { XB_RX_64, XB_RX_16, XB_RX_EXPLICIT, XB_RX_16, XB_RX_64 };
	for (size_t i = 0; i < 5; i++) {
		next_sample(&rec, &prev);
		xbt_assert_sample(&rec, want[i], want_type[i]);
		assert_counters_grow(&prev, &rec);
		prev = rec;
	}
	assert_int_equal(rec.frames_ok, ok0 + 5 + 2);
	assert_int_equal(rec.checksum_errors, 1);
	assert_int_equal(rec.frames_aborted, 1);
	assert_int_equal(rec.escape_errors, 0);
	assert_int_equal(rec.length_errors, 0);
	assert_int_equal(rec.unknown_frames, 1);
	assert_int_equal(rec.payload_errors, 1);
	assert_int_equal(rec.samples_missed, 1 + 1 + 3);
	assert_int_equal(rec.bytes_discarded, sizeof garbage + bad_bytes + cut_bytes);
	assert_int_equal(rec.device_losses, 0);

	/* no data: one NO_DATA record, not before no_data_s, with the last
	 * values and counters; nothing more while it lasts; heartbeat alive */
	const struct ch_xbee_rec last_sample = rec;
	assert_int_equal(next_rec(&rec, WAIT_MS), 1);
	assert_int_equal(rec.link_state, CH_XBEE_LINK_NO_DATA);
	assert_true(rec.h.t_ns - last_sample.h.t_ns >= (int64_t)NO_DATA_MS * 1000000);
	assert_int_equal(rec.sample_counter, last_sample.sample_counter);
	assert_true(rec.omega2_rad_s == last_sample.omega2_rad_s);
	assert_true(rec.domega2_rad_s2 == last_sample.domega2_rad_s2);
	assert_int_equal(rec.frames_ok, last_sample.frames_ok);
	assert_int_equal(rec.samples_missed, last_sample.samples_missed);
	assert_int_equal(rec.bytes_discarded, last_sample.bytes_discarded);
	int64_t hb0 = bus_reader_heartbeat_ns(fx.r);
	assert_int_equal(next_rec(&rec, 3 * NO_DATA_MS), 0);
	int64_t hb1 = bus_reader_heartbeat_ns(fx.r);
	assert_true(hb1 > hb0);
	assert_true(bus_now_ns() - hb1 < 2000 * 1000000LL);
	assert_non_null(strstr(log_text(), "no sample for"));

	/* data again after no data */
	s.n = 0;
	xbt_put_sample(&s, 2, XB_RX_16, c);
	send_stream(&s);
	next_sample(&rec, NULL);
	xbt_assert_sample(&rec, c, XB_RX_16);
	assert_int_equal(rec.samples_missed, 5);

	stop_xbeed();
	/* the segment stays, its last record readable */
	bus_reader_close(fx.r);
	fx.r = bus_reader_open(fx.inst, CH_XBEE, CH_TYPE_XBEE, sizeof(struct ch_xbee_rec),
			       BUS_FROM_HEAD);
	assert_non_null(fx.r);
	assert_int_equal(bus_reader_latest(fx.r, &rec), 1);
	assert_int_equal(rec.sample_counter, c);
	assert_int_equal(bus_reader_writer_alive(fx.r), 0);
}

static void test_device_lost_and_back(void **state)
{
	(void)state;
	pty_plug();
	start_xbeed();
	static struct xbt_stream s;
	struct ch_xbee_rec rec, prev;
	s.n = 0;
	for (uint32_t c = 1; c <= 5; c++)
		xbt_put_sample(&s, 2, XB_RX_64, c);
	send_stream(&s);
	for (uint32_t c = 1; c <= 5; c++) {
		next_sample(&rec, c == 1 ? NULL : &prev);
		xbt_assert_sample(&rec, c, XB_RX_64);
		prev = rec;
	}

	pty_unplug();
	do /* a NO_DATA record may come first if this machine was slow */
		assert_int_equal(next_rec(&rec, WAIT_MS), 1);
	while (rec.link_state == CH_XBEE_LINK_NO_DATA);
	assert_int_equal(rec.link_state, CH_XBEE_LINK_DEVICE_LOST);
	assert_int_equal(rec.device_losses, 1);
	assert_int_equal(rec.sample_counter, 5);
	assert_int_equal(rec.frames_ok, 5);
	assert_true(log_has("device lost", WAIT_MS));
	assert_true(log_has("cannot open", WAIT_MS)); /* the reopen attempts fail */
	assert_int_equal(waitpid(fx.pid, NULL, WNOHANG), 0); /* still up */
	assert_int_equal(next_rec(&rec, 2 * NO_DATA_MS), 0); /* lost is not turned into no data */

	/* plugged back in: the same path, a new pty; the sensor went on
	 * counting meanwhile, which is no gap */
	pty_plug();
	s.n = 0;
	for (uint32_t c = 100; c < 110; c++)
		xbt_put_sample(&s, 2, XB_RX_16, c);
	send_stream(&s);
	for (uint32_t c = 100; c < 110; c++) {
		next_sample(&rec, NULL);
		xbt_assert_sample(&rec, c, XB_RX_16);
		assert_int_equal(rec.device_losses, 1);
		assert_int_equal(rec.samples_missed, 0);
		assert_int_equal(rec.frames_ok, 5 + (c - 99));
	}
	stop_xbeed();
}

static void test_device_missing_at_start(void **state)
{
	(void)state;
	start_xbeed(); /* no pty yet */
	assert_non_null(strstr(log_text(), "not there yet"));
	assert_true(log_has("cannot open", WAIT_MS));
	struct ch_xbee_rec rec;
	/* no data since start: one NO_DATA record, no values */
	assert_int_equal(next_rec(&rec, WAIT_MS), 1);
	assert_int_equal(rec.link_state, CH_XBEE_LINK_NO_DATA);
	assert_true(rec.omega2_rad_s != rec.omega2_rad_s); /* NaN: no sample yet */
	assert_int_equal(rec.frames_ok, 0);
	pty_plug();
	static struct xbt_stream s;
	s.n = 0;
	xbt_put_sample(&s, 2, XB_RX_ZIGBEE, 42);
	send_stream(&s);
	next_sample(&rec, NULL);
	xbt_assert_sample(&rec, 42, XB_RX_ZIGBEE);
	assert_int_equal(rec.device_losses, 0);
	assert_true(log_has("receiving samples", WAIT_MS));
	stop_xbeed();
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_samples_errors_no_data_and_stop, xbp_setup,
						xbp_teardown),
		cmocka_unit_test_setup_teardown(test_device_lost_and_back, xbp_setup, xbp_teardown),
		cmocka_unit_test_setup_teardown(test_device_missing_at_start, xbp_setup,
						xbp_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
