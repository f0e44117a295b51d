/*
 * test_can.c - the CAN transport. The hub (in a thread, as rigsim runs it):
 * a frame from one client reaches every other client and not its sender,
 * with the hub's monotonic time; receive filters; injected error frames
 * (sent by the emulator's client) reach filtered clients and decode as
 * bus-off / error-passive; the
 * io_uring receive path gives the same frames; a client that leaves is
 * dropped, a hub that goes away is reported. SocketCAN: runs on vcan0
 * where the kernel has it, and says why it skips where not.
 */
#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "drivers/can/can_error.h"
#include "drivers/can/can_hub.h"
#include "drivers/can/can_port.h"
#include "tests/testutil.h"

static struct can_hub hub;
static atomic_int hub_stop;
static char hub_path[64], ifname[80];

static void *hub_thread(void *arg)
{
	(void)arg;
	while (!atomic_load(&hub_stop))
		if (can_hub_run(&hub, 10) < 0)
			break;
	return NULL;
}

static pthread_t start_hub(void)
{
	snprintf(hub_path, sizeof hub_path, "/tmp/rtrig-canhub.%d", (int)getpid());
	snprintf(ifname, sizeof ifname, "hub:%s", hub_path);
	char err[CAN_PORT_ERR_MAX];
	if (can_hub_open(&hub, hub_path, err) < 0)
		fail_msg("%s", err);
	atomic_store(&hub_stop, 0);
	pthread_t t;
	assert_int_equal(pthread_create(&t, NULL, hub_thread, NULL), 0);
	return t;
}

static void stop_hub(pthread_t t)
{
	atomic_store(&hub_stop, 1);
	assert_int_equal(pthread_join(t, NULL), 0);
	can_hub_close(&hub);
}

static void open_port(struct can_port *p, const struct can_filter *f, size_t nf)
{
	char err[CAN_PORT_ERR_MAX];
	if (can_port_open(p, ifname, f, nf, err) < 0)
		fail_msg("%s", err);
}

/* Waits (bounded) for the hub to count n clients. */
static void wait_clients(int n)
{
	for (int i = 0; i < 500 && can_hub_clients(&hub) != n; i++)
		tu_sleep_ms(2);
	assert_int_equal(can_hub_clients(&hub), n);
}

/* Receives one frame within 2 s: 1, or 0 on timeout. */
static int recv_wait(struct can_port *p, struct can_frame *f, int64_t *t)
{
	for (int i = 0; i < 1000; i++) {
		int rc = can_port_recv(p, f, t);
		if (rc != 0)
			return rc;
		tu_sleep_ms(2);
	}
	return 0;
}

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
	pthread_t t = start_hub();
	struct can_port a, b, c;
	const struct can_filter only_200 = { .can_id = 0x200, .can_mask = CAN_SFF_MASK };
	open_port(&a, NULL, 0);
	open_port(&b, NULL, 0);
	open_port(&c, &only_200, 1);
	wait_clients(3);

	struct can_frame f = { .can_id = 0x181, .len = 8, .data = { 1, 2, 3, 4, 5, 6, 7, 8 } }, g;
	int64_t before = bus_now_ns(), ts;
	assert_int_equal(can_port_send(&a, &f), 0);
	assert_int_equal(recv_wait(&b, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x181);
	assert_memory_equal(g.data, f.data, 8);
	assert_true(ts >= before && ts <= bus_now_ns());
	f.can_id = 0x200;
	assert_int_equal(can_port_send(&a, &f), 0);
	assert_int_equal(recv_wait(&c, &g, &ts), 1); /* 0x181 was filtered out */
	assert_int_equal(g.can_id, 0x200);
	assert_int_equal(c.filtered, 1);
	assert_int_equal(recv_wait(&b, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x200);
	assert_int_equal(can_port_recv(&a, &g, &ts), 0); /* never its own frames */

	/* a bus-off injected by the emulator (a client) reaches every other
	 * client, filters or not */
	struct can_frame e;
	can_error_frame(&e, CANE_BUS_OFF | CANE_ERROR_PASSIVE);
	assert_int_equal(can_port_send(&a, &e), 0);
	assert_int_equal(recv_wait(&c, &g, &ts), 1);
	assert_int_equal(can_error_decode(&g), CANE_BUS_OFF | CANE_ERROR_PASSIVE);
	assert_true(can_error_is_safety(can_error_decode(&g)));
	assert_int_equal(recv_wait(&b, &g, &ts), 1);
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

	/* a client leaves; then the hub goes away */
	can_port_close(&c);
	wait_clients(2);
	stop_hub(t);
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

static void test_open_errors(void **state)
{
	(void)state;
	struct can_port p;
	char err[CAN_PORT_ERR_MAX];
	assert_int_equal(can_port_open(&p, "hub:/nonexistent/hub.sock", NULL, 0, err), -1);
	assert_non_null(strstr(err, "is rigsim running?"));
	struct can_filter many[CAN_PORT_MAX_FILTERS + 1] = { { 0, 0 } };
	assert_int_equal(can_port_open(&p, "vcan0", many, CAN_PORT_MAX_FILTERS + 1, err), -1);
	assert_non_null(strstr(err, "filters, at most"));
}

static void test_socketcan_on_vcan(void **state)
{
	(void)state;
	struct can_port a, b;
	char err[CAN_PORT_ERR_MAX];
	if (can_port_open(&a, "vcan0", NULL, 0, err) < 0) {
		printf("skipped: SocketCAN on vcan0 is not available here: %s\n", err);
		assert_non_null(strstr(err, "vcan0"));
		skip();
	}
	assert_int_equal(can_port_open(&b, "vcan0", NULL, 0, err), 0);
	struct can_frame f = { .can_id = 0x123, .len = 2, .data = { 0xAB, 0xCD } }, g;
	int64_t ts;
	assert_int_equal(can_port_send(&a, &f), 0);
	assert_int_equal(recv_wait(&b, &g, &ts), 1);
	assert_int_equal(g.can_id, 0x123);
	can_port_close(&a);
	can_port_close(&b);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_error_frames),
		cmocka_unit_test(test_hub_relays_filters_and_injects),
		cmocka_unit_test(test_open_errors),
		cmocka_unit_test(test_socketcan_on_vcan),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
