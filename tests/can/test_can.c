/*
 * test_can.c - the CAN transport. The hub (in a thread, as rigsim runs it):
 * a frame from one client reaches every other client and not its sender,
 * with the hub's monotonic time; receive filters; injected error frames
 * (sent by the emulator's client) reach filtered clients and decode as
 * bus-off / error-passive; the io_uring receive path gives the same frames;
 * a client that leaves is dropped, a hub that goes away is reported.
 * The kernel's rules, which the hub's port applies as SocketCAN does
 * (can_filter_pass, on the identifiers of Documentation/networking/can.rst
 * and net/can/af_can.c): mask and identifier, CAN_INV_FILTER, the 11-bit
 * narrowing of an SFF filter with CAN_EFF_FLAG in its mask, error frames
 * by the error mask only (and the kernel's error filters), through a hub
 * client too. Receive stamps across a wall-clock step and a late read
 * without one (can_port_stamp_to_mono) and the reopening back-off
 * (can_backoff). SocketCAN: on a vcan interface the test creates (or an
 * existing vcan0) where the kernel has it, and says why it skips where
 * not. The interface's state (down, gone) as the
 * hub plays it: test_can_iface.c.
 */
#include <errno.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "drivers/can/can_backoff.h"
#include "drivers/can/can_error.h"
#include "drivers/can/can_hub.h"
#include "drivers/can/can_port.h"
#include "tests/testutil.h"
#include "tests/can/can_testlib.h"
#include "tests/can/vcan_make.h"

static void test_error_frames(void **state)
{
	(void)state;
	for (uint32_t bit = 1; bit <= CANE_BUS_ERROR; bit <<= 1) {
		struct can_frame f;
		can_error_frame(&f, bit);
		assert_int_equal(can_error_decode(&f), bit);
		assert_string_not_equal(can_error_name(bit), "?");
	}
	struct can_frame f;
	can_error_frame(&f, CANE_BUS_OFF | CANE_ERROR_PASSIVE);
	assert_true(can_error_is_safety(can_error_decode(&f)));
	can_error_frame(&f, CANE_WARNING);
	assert_false(can_error_is_safety(can_error_decode(&f)));
	struct can_frame data = { .can_id = 0x181, .len = 8 };
	assert_int_equal(can_error_decode(&data), 0);
}

static void test_hub_relays_filters_and_injects(void **state)
{
	(void)state;
	pthread_t t = ct_start_hub();
	struct can_port a, b, c;
	const struct can_filter only_200 = { .can_id = 0x200, .can_mask = CAN_SFF_MASK };
	ct_open_port(&a, NULL, 0);
	ct_open_port(&b, NULL, 0);
	ct_open_port(&c, &only_200, 1);
	ct_wait_clients(3);

	struct can_frame f = { .can_id = 0x181, .len = 8, .data = { 1, 2, 3, 4, 5, 6, 7, 8 } }, g;
	int64_t before = bus_now_ns(), ts;
	assert_int_equal(can_port_send(&a, &f), 0);
	assert_int_equal(ct_recv_wait(&b, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x181);
	assert_memory_equal(g.data, f.data, 8);
	assert_true(ts >= before && ts <= bus_now_ns());
	f.can_id = 0x200;
	assert_int_equal(can_port_send(&a, &f), 0);
	assert_int_equal(ct_recv_wait(&c, &g, &ts), 1); /* 0x181 was filtered out */
	assert_int_equal(g.can_id, 0x200);
	assert_int_equal(c.filtered, 1);
	assert_int_equal(ct_recv_wait(&b, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x200);
	assert_int_equal(can_port_recv(&a, &g, &ts), 0); /* never its own frames */

	/* a bus-off injected by the emulator (a client) reaches every other
	 * client, filters or not */
	struct can_frame e;
	can_error_frame(&e, CANE_BUS_OFF | CANE_ERROR_PASSIVE);
	assert_int_equal(can_port_send(&a, &e), 0);
	assert_int_equal(ct_recv_wait(&c, &g, &ts), 1);
	assert_int_equal(can_error_decode(&g), CANE_BUS_OFF | CANE_ERROR_PASSIVE);
	assert_true(can_error_is_safety(can_error_decode(&g)));
	assert_int_equal(ct_recv_wait(&b, &g, &ts), 1);
	assert_int_equal(can_error_decode(&g), CANE_BUS_OFF | CANE_ERROR_PASSIVE);

	/* the io_uring path */
	struct io_uring ring;
	assert_int_equal(io_uring_queue_init(4, &ring, 0), 0);
	struct can_rx_slot slot;
	can_port_prep_recv(&b, io_uring_get_sqe(&ring), &slot);
	assert_int_equal(io_uring_submit(&ring), 1);
	f.can_id = 0x701;
	f.len = 1;
	f.data[0] = 0x05;
	assert_int_equal(can_port_send(&c, &f), 0);
	struct io_uring_cqe *cqe;
	assert_int_equal(io_uring_wait_cqe(&ring, &cqe), 0);
	int got = can_port_complete_recv(&b, &slot, cqe->res, &g, &ts);
	io_uring_cqe_seen(&ring, cqe);
	assert_int_equal(got, 1);
	assert_int_equal(g.can_id, 0x701);
	assert_int_equal(g.data[0], 0x05);
	io_uring_queue_exit(&ring);

	/* a client leaves; then the ct_hub goes away */
	can_port_close(&c);
	ct_wait_clients(2);
	ct_stop_hub(t);
	int rc = 0;
	for (int i = 0; i < 500 && rc == 0; i++) {
		rc = can_port_recv(&a, &g, &ts);
		if (rc == 1) /* the frame c sent last */
			rc = 0;
		tu_sleep_ms(2);
	}
	assert_int_equal(rc, -ECONNRESET);
	can_port_close(&a);
	can_port_close(&b);
}

/* An error frame of these linux/can/error.h classes. */
static canid_t err_id(canid_t classes)
{
	return CAN_ERR_FLAG | classes;
}

static void test_filter_kernel_rules(void **state)
{
	(void)state;
	const can_err_mask_t all = CAN_ERR_MASK;
	/* no list: the kernel's default filter, every data frame */
	assert_true(can_filter_pass(NULL, 0, all, 0x123));
	assert_true(can_filter_pass(NULL, 0, all, 0x12345678 | CAN_EFF_FLAG));
	assert_true(can_filter_pass(NULL, 0, all, 0x123 | CAN_RTR_FLAG));

	/* can.rst: mask CAN_SFF_MASK lets SFF 0x123 pass, and every EFF identifier
	 * whose low 11 bits are 0x123 (0x1ABCD123 here) */
	const struct can_filter sff = { 0x123, CAN_SFF_MASK };
	assert_true(can_filter_pass(&sff, 1, all, 0x123));
	assert_false(can_filter_pass(&sff, 1, all, 0x124));
	assert_true(can_filter_pass(&sff, 1, all, 0x123 | CAN_EFF_FLAG));
	assert_true(can_filter_pass(&sff, 1, all, 0x1ABCD123 | CAN_EFF_FLAG));
	assert_true(can_filter_pass(&sff, 1, all, 0x123 | CAN_RTR_FLAG));
	/* ... and with CAN_EFF_FLAG | CAN_RTR_FLAG in the mask, only SFF 0x123 */
	const struct can_filter exact = { 0x123, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG };
	assert_true(can_filter_pass(&exact, 1, all, 0x123));
	assert_false(can_filter_pass(&exact, 1, all, 0x123 | CAN_EFF_FLAG));
	assert_false(can_filter_pass(&exact, 1, all, 0x123 | CAN_RTR_FLAG));
	const struct can_filter eff = { 0x12345678 | CAN_EFF_FLAG,
					CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG };
	assert_true(can_filter_pass(&eff, 1, all, 0x12345678 | CAN_EFF_FLAG));
	assert_false(can_filter_pass(&eff, 1, all, 0x678));
	assert_false(can_filter_pass(&eff, 1, all, 0x12345679 | CAN_EFF_FLAG));
	/* an SFF filter with CAN_EFF_FLAG in its mask: the kernel narrows the
	 * mask to 11 bits (stray upper bits of an SFF identifier do not count) */
	const struct can_filter wide = { 0x123, CAN_EFF_MASK | CAN_EFF_FLAG };
	assert_true(can_filter_pass(&wide, 1, all, 0x123 | 0x1000));
	assert_false(can_filter_pass(&wide, 1, all, 0x123 | CAN_EFF_FLAG));
	/* a range; two filters are OR'ed */
	const struct can_filter two[2] = { { 0x200, 0x700 }, { 0x123, CAN_SFF_MASK } };
	assert_true(can_filter_pass(two, 2, all, 0x2FF));
	assert_false(can_filter_pass(two, 2, all, 0x300));
	assert_true(can_filter_pass(two, 2, all, 0x123));
	assert_false(can_filter_pass(two, 1, all, 0x123));
	/* CAN_INV_FILTER: everything but the match */
	const struct can_filter inv = { 0x123 | CAN_INV_FILTER, CAN_SFF_MASK };
	assert_false(can_filter_pass(&inv, 1, all, 0x123));
	assert_true(can_filter_pass(&inv, 1, all, 0x124));
	const struct can_filter inv_all = { CAN_INV_FILTER, 0 };
	assert_false(can_filter_pass(&inv_all, 1, all, 0x124));

	/* error frames: by the error mask, never by the data filters */
	const struct can_filter everything = { 0, 0 };
	assert_true(can_filter_pass(&exact, 1, all, err_id(CAN_ERR_BUSOFF)));
	assert_true(can_filter_pass(NULL, 0, CAN_ERR_BUSOFF, err_id(CAN_ERR_BUSOFF)));
	assert_false(can_filter_pass(NULL, 0, CAN_ERR_BUSOFF, err_id(CAN_ERR_CRTL)));
	assert_false(can_filter_pass(&everything, 1, 0, err_id(CAN_ERR_BUSOFF)));
	assert_false(can_filter_pass(&inv_all, 1, 0, err_id(CAN_ERR_BUSOFF)));
	assert_false(can_filter_pass(NULL, 0, all, CAN_ERR_FLAG)); /* no class: nothing meets it */
	/* a filter with CAN_ERR_FLAG in its mask is an error filter to the
	 * kernel: it passes those classes and no data frame */
	const struct can_filter ef = { 0, CAN_ERR_FLAG | CAN_ERR_BUSOFF };
	assert_true(can_filter_pass(&ef, 1, 0, err_id(CAN_ERR_BUSOFF | CAN_ERR_CRTL)));
	assert_false(can_filter_pass(&ef, 1, 0, err_id(CAN_ERR_CRTL)));
	assert_false(can_filter_pass(&ef, 1, all, 0x000));
}

static void test_stamp_across_clock_steps(void **state)
{
	(void)state;
	const int64_t s = 1000000000LL, ms = 1000000LL;
	int64_t real = 1700000000LL * s, mono = 5000 * s;
	struct can_stamp_clock k = { .since_mono_ns = mono - 60 * s };
	bool rep = true;
	/* a stamp 1 ms before the read: 1 ms before the monotonic time */
	assert_int_equal(can_port_stamp_to_mono(&k, real - ms, real, mono, &rep), mono - ms);
	assert_false(rep);
	assert_int_equal(can_port_stamp_to_mono(&k, real, real, mono, &rep), mono);
	assert_false(rep);
	/* a late read (the process stalled 5 s, the frames waited in the
	 * socket), no clock step: the frames keep their own times */
	mono += 5 * s;
	real += 5 * s;
	assert_int_equal(can_port_stamp_to_mono(&k, real - 5 * s + ms, real, mono, &rep),
			 mono - 5 * s + ms);
	assert_false(rep);
	/* NTP slewing at 500 ppm for 10 s between reads: no step */
	mono += 10 * s;
	real += 10 * s + 5 * ms;
	assert_int_equal(can_port_stamp_to_mono(&k, real - ms, real, mono, &rep), mono - ms);
	assert_false(rep);
	/* a stamp before the port opened cannot be: replaced */
	assert_int_equal(can_port_stamp_to_mono(&k, real - 120 * s, real, mono, &rep), mono);
	assert_true(rep);
	/* NTP's first sync on a board without RTC: the wall clock jumps years
	 * between two reads; a frame stamped before it (the 1970s) and read
	 * after is replaced, and so, for CAN_PORT_STEP_HOLD_NS, is any stamp
	 * older than the window; one inside the window stands */
	const int64_t boot_real = 42 * s;
	int64_t real0 = boot_real, mono0 = mono + 1 * ms;
	struct can_stamp_clock b = { .since_mono_ns = mono0 - 10 * s };
	assert_int_equal(can_port_stamp_to_mono(&b, real0 - ms, real0, mono0, &rep), mono0 - ms);
	assert_false(rep);
	int64_t mono1 = mono0 + 2 * ms, real1 = real;
	assert_int_equal(can_port_stamp_to_mono(&b, real0 + ms, real1, mono1, &rep), mono1);
	assert_true(rep);
	int64_t w = CAN_PORT_STAMP_WINDOW_NS;
	assert_int_equal(can_port_stamp_to_mono(&b, real1 - w, real1, mono1, &rep), mono1 - w);
	assert_false(rep);
	assert_int_equal(can_port_stamp_to_mono(&b, real1 - w - 1, real1, mono1, &rep), mono1);
	assert_true(rep);
	/* once the hold has passed, a late read keeps its stamps again */
	int64_t mono2 = mono1 + CAN_PORT_STEP_HOLD_NS + s, real2 = real1 + CAN_PORT_STEP_HOLD_NS + s;
	assert_int_equal(can_port_stamp_to_mono(&b, real2 - 2 * s, real2, mono2, &rep),
			 mono2 - 2 * s);
	assert_false(rep);
	/* the clock stepped back between the stamp and the read: the frame
	 * would be in the future */
	assert_int_equal(can_port_stamp_to_mono(&k, real + 3600 * s, real, mono, &rep), mono);
	assert_true(rep);
	assert_int_equal(can_port_stamp_to_mono(&k, real + 1, real, mono, &rep), mono);
	assert_true(rep);
}

static void test_backoff(void **state)
{
	(void)state;
	struct can_backoff b;
	can_backoff_init(&b, 50, 2000);
	const int64_t ms = 1000000LL;
	assert_true(can_backoff_due(&b, 0));
	const int want[] = { 50, 100, 200, 400, 800, 1600, 2000, 2000 };
	int64_t now = 1000 * ms;
	for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
		assert_int_equal(can_backoff_fail(&b, now), want[i]);
		assert_false(can_backoff_due(&b, now + want[i] * ms - 1));
		assert_true(can_backoff_due(&b, now + want[i] * ms));
		now += want[i] * ms; /* an open then, and it fails at once */
	}
	can_backoff_proven(&b); /* a frame came: the next failure waits the least */
	assert_int_equal(can_backoff_fail(&b, now), 50);
	assert_int_equal(can_backoff_fail(&b, now), 100);
}

static void test_hub_filters_like_the_kernel(void **state)
{
	(void)state;
	pthread_t t = ct_start_hub();
	struct can_port a, b;
	/* the drive's heartbeat and bus-off only: servod-like */
	const struct can_filter hb = { 0x701, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG };
	ct_open_port(&a, NULL, 0);
	ct_open_port(&b, &hb, 1);
	b.err_mask = CAN_ERR_BUSOFF;
	ct_wait_clients(2);
	struct can_frame e_off, e_pass, g;
	can_error_frame(&e_off, CANE_BUS_OFF);
	can_error_frame(&e_pass, CANE_ERROR_PASSIVE); /* CAN_ERR_CRTL: not in b's mask */
	const struct can_frame sent[] = {
		{ .can_id = 0x182, .len = 8 },                /* the load cell's TPDO */
		{ .can_id = 0x701 | CAN_EFF_FLAG, .len = 1 },
		{ .can_id = 0x701 | CAN_RTR_FLAG, .len = 0 },
		e_pass,
		{ .can_id = 0x701, .len = 1, .data = { 0x05 } },
		e_off,
	};
	for (size_t i = 0; i < sizeof sent / sizeof sent[0]; i++)
		assert_int_equal(can_port_send(&a, &sent[i]), 0);
	assert_int_equal(ct_recv_rc(&b, &g), 1);
	assert_int_equal(g.can_id, 0x701);
	assert_int_equal(ct_recv_rc(&b, &g), 1);
	assert_int_equal(can_error_decode(&g), CANE_BUS_OFF);
	tu_sleep_ms(20);
	assert_int_equal(can_port_recv(&b, &g, &(int64_t){ 0 }), 0); /* nothing else */
	assert_int_equal(b.rx, 2);
	can_port_close(&a);
	can_port_close(&b);
	ct_stop_hub(t);
}

static void test_open_errors(void **state)
{
	(void)state;
	struct can_port p;
	char err[CAN_PORT_ERR_MAX];
	assert_int_equal(can_port_open(&p, "hub:/nonexistent/ct_hub.sock", NULL, 0, err), -1);
	assert_non_null(strstr(err, "is rigsim running?"));
	struct can_filter many[CAN_PORT_MAX_FILTERS + 1] = { { 0, 0 } };
	assert_int_equal(can_port_open(&p, "vcan0", many, CAN_PORT_MAX_FILTERS + 1, err), -1);
	assert_non_null(strstr(err, "filters, at most"));
}

/* SocketCAN itself, on a vcan interface of the test's own (created over
 * rtnetlink, deleted after), or on an existing vcan0 where it cannot make
 * one: frames relayed to the other sockets in order, the kernel's receive
 * filters, receive stamps on the monotonic clock, and the interface's state
 * as the kernel reports it to a raw socket (down: ENETDOWN, unregistered:
 * ENODEV; what the hub plays in test_can_iface.c). */
static void test_socketcan_on_vcan(void **state)
{
	(void)state;
	char name[IFNAMSIZ], made_err[CAN_PORT_ERR_MAX], err[CAN_PORT_ERR_MAX];
	snprintf(name, sizeof name, "rtvcan%d", (int)(getpid() % 100000));
	bool own = vcan_create(name, made_err, sizeof made_err) == 0;
	if (!own)
		snprintf(name, sizeof name, "vcan0");
	struct can_port a, b, c;
	if (can_port_open(&a, name, NULL, 0, err) < 0) {
		printf("skipped: SocketCAN is not available here: %s; and %s\n", made_err, err);
		assert_non_null(strstr(err, "vcan0"));
		skip();
	}
	const struct can_filter only_123 = { .can_id = 0x123, .can_mask = CAN_SFF_MASK };
	assert_int_equal(can_port_open(&b, name, &only_123, 1, err), 0);
	assert_int_equal(can_port_open(&c, name, NULL, 0, err), 0);
	int64_t t0 = ct_mono_ns();
	const struct can_frame f1 = { .can_id = 0x124, .len = 1, .data = { 0x01 } };
	const struct can_frame f2 = { .can_id = 0x123, .len = 2, .data = { 0xAB, 0xCD } };
	assert_int_equal(can_port_send(&a, &f1), 0);
	assert_int_equal(can_port_send(&a, &f2), 0);
	struct can_frame g;
	int64_t ts;
	/* c: both, in order, stamped between the send and the read */
	assert_int_equal(ct_recv_wait(&c, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x124);
	assert_true(ts >= t0 && ts <= ct_mono_ns());
	assert_int_equal(ct_recv_wait(&c, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x123);
	assert_memory_equal(g.data, f2.data, 2);
	/* b: the kernel's filter passed 0x123 only */
	assert_int_equal(ct_recv_wait(&b, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x123);
	assert_int_equal(ct_recv_rc(&b, &g), 0);
	/* a: not its own frames (CAN_RAW_RECV_OWN_MSGS off) */
	assert_int_equal(ct_recv_rc(&a, &g), 0);
	if (own) {
		assert_int_equal(vcan_set_up(name, false, err, sizeof err), 0);
		assert_int_equal(ct_recv_wait(&c, &g, &ts), -ENETDOWN);
		assert_int_equal(vcan_delete(name, err, sizeof err), 0);
		assert_int_equal(ct_recv_wait(&b, &g, &ts), -ENODEV);
	} else {
		printf("(on the existing vcan0: %s; its state left alone)\n", made_err);
	}
	can_port_close(&a);
	can_port_close(&b);
	can_port_close(&c);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_error_frames),
		cmocka_unit_test(test_hub_relays_filters_and_injects),
		cmocka_unit_test(test_filter_kernel_rules),
		cmocka_unit_test(test_stamp_across_clock_steps),
		cmocka_unit_test(test_backoff),
		cmocka_unit_test(test_hub_filters_like_the_kernel),
		cmocka_unit_test(test_open_errors),
		cmocka_unit_test(test_socketcan_on_vcan),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
