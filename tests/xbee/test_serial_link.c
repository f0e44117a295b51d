/*
 * test_serial_link.c - xbeed's serial port on a pty standing in for a USB
 * serial adapter: bytes written at the far end arrive through io_uring, in
 * order and complete; closing the far end (the adapter unplugged) is
 * reported as lost, reopening fails while the device is gone and succeeds
 * once it is back (the symlink the config names points at a new pty),
 * without the link being set up again; while it stays gone the attempts
 * back off, doubling from 100 ms to the 5 s cap, each no sooner than the
 * wait it announced, and an open starts the back-off over; a port left with hardware and
 * software flow control, two stop bits and a wrong rate by its last user
 * is set to raw 8N1 at the configured rate with no flow control, the
 * settings read back, and the bytes already waiting in it are kept (frames
 * sent while the port was opened are good ones). Bad
 * rates and non-tty devices are refused with their reason.
 */
#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "drivers/xbee/serial_link.h"
#include "tests/testutil.h"

struct seen {
	uint8_t bytes[8192];
	size_t n;
	int opened, lost, failed;
	char last[SERIAL_ERR_MAX];
};

static void on_bytes(void *arg, const uint8_t *b, size_t n)
{
	struct seen *s = arg;
	if (s->n + n <= sizeof s->bytes)
		memcpy(s->bytes + s->n, b, n);
	s->n += n;
}

static void on_event(void *arg, enum serial_event ev, const char *msg)
{
	struct seen *s = arg;
	s->opened += ev == SERIAL_OPENED;
	s->lost += ev == SERIAL_LOST;
	s->failed += ev == SERIAL_OPEN_FAILED;
	snprintf(s->last, sizeof s->last, "%s", msg);
}

/* A pty whose slave the link path points at; returns the master. */
static int new_pty(const char *link)
{
	int master, slave;
	char name[128];
	assert_int_equal(openpty(&master, &slave, name, NULL, NULL), 0);
	close(slave); /* the link opens it by name */
	unlink(link);
	assert_int_equal(symlink(name, link), 0);
	return master;
}

static void run_until(struct serial_link *l, struct seen *s, int *counter, int want, int max_ms)
{
	for (int t = 0; t < max_ms && *counter < want; t += 20)
		assert_int_equal(serial_link_run(l, 20), 0);
	(void)s;
}

static void test_bytes_loss_and_reopen(void **state)
{
	(void)state;
	char link[64];
	snprintf(link, sizeof link, "/tmp/rtrig-xbee-test.%d", (int)getpid());
	int master = new_pty(link);
	static struct seen s;
	struct serial_link l;
	char err[SERIAL_ERR_MAX];
	assert_int_equal(serial_link_init(&l, link, 115200, on_bytes, on_event, &s, err), 0);
	assert_int_equal(s.opened, 1);

	uint8_t out[3000];
	for (size_t i = 0; i < sizeof out; i++)
		out[i] = (uint8_t)(i * 13);
	for (size_t at = 0; at < sizeof out;) {
		ssize_t w = write(master, out + at, sizeof out - at > 500 ? 500 : sizeof out - at);
		assert_true(w > 0);
		at += (size_t)w;
		assert_int_equal(serial_link_run(&l, 10), 0);
	}
	size_t want = sizeof out;
	for (int t = 0; t < 2000 && s.n < want; t += 10)
		assert_int_equal(serial_link_run(&l, 10), 0);
	assert_int_equal(s.n, want);
	assert_memory_equal(s.bytes, out, want);

	/* unplugged */
	close(master);
	run_until(&l, &s, &s.lost, 1, 2000);
	assert_int_equal(s.lost, 1);
	assert_non_null(strstr(s.last, link));
	run_until(&l, &s, &s.failed, 1, 2000); /* the device node is gone */
	assert_true(s.failed >= 1);
	assert_non_null(strstr(s.last, "cannot open"));

	/* plugged back in */
	master = new_pty(link);
	run_until(&l, &s, &s.opened, 2, 10000);
	assert_int_equal(s.opened, 2);
	assert_int_equal(write(master, "again", 5), 5);
	size_t before = s.n;
	for (int t = 0; t < 2000 && s.n < before + 5; t += 10)
		assert_int_equal(serial_link_run(&l, 10), 0);
	assert_int_equal(s.n, before + 5);
	assert_memory_equal(s.bytes + before, "again", 5);
	assert_int_equal(l.opens, 2);
	assert_int_equal(l.losses, 1);
	serial_link_close(&l);
	close(master);
	unlink(link);
}

struct attempts {
	int n;
	int retry_ms[16];
	int64_t t_ns[16];
};

static void on_attempt(void *arg, enum serial_event ev, const char *msg)
{
	struct attempts *a = arg;
	const char *r = strstr(msg, "retrying in ");
	if (ev != SERIAL_OPEN_FAILED || a->n >= 16 || !r)
		return;
	a->retry_ms[a->n] = atoi(r + strlen("retrying in "));
	a->t_ns[a->n++] = tu_mono_ns();
}

static void test_reopen_backs_off(void **state)
{
	(void)state;
	char link[64];
	snprintf(link, sizeof link, "/tmp/rtrig-xbee-backoff.%d", (int)getpid());
	unlink(link);
	static struct attempts a;
	struct serial_link l;
	char err[SERIAL_ERR_MAX];
	/* the device absent from the start: the first attempt fails at once */
	assert_int_equal(serial_link_init(&l, link, 115200, NULL, on_attempt, &a, err), 0);
	for (int t = 0; t < 3000 && a.n < 5; t += 10)
		assert_int_equal(serial_link_run(&l, 10), 0);
	assert_int_equal(a.n, 5);
	for (int i = 0; i < 5; i++)
		assert_int_equal(a.retry_ms[i], SERIAL_BACKOFF_MIN_MS << i);
	for (int i = 1; i < 5; i++) {
		double gap_ms = (double)(a.t_ns[i] - a.t_ns[i - 1]) * 1e-6;
		print_message("attempt %d: %.0f ms after the one before (announced %d ms)\n", i + 1,
			      gap_ms, a.retry_ms[i - 1]);
		assert_true(gap_ms >= a.retry_ms[i - 1] - 1);       /* never sooner */
		assert_true(gap_ms <= a.retry_ms[i - 1] + 500);     /* scheduling slack only */
	}
	/* the cap: from 4 s the next wait is 5 s and stays there */
	l.backoff_ms = 4000;
	l.retry_at_ns = 0;
	int n0 = a.n;
	for (int t = 0; t < 500 && a.n < n0 + 1; t += 10)
		assert_int_equal(serial_link_run(&l, 10), 0);
	assert_int_equal(a.retry_ms[n0], 4000);
	assert_int_equal(l.backoff_ms, SERIAL_BACKOFF_MAX_MS);
	l.retry_at_ns = 0;
	for (int t = 0; t < 500 && a.n < n0 + 2; t += 10)
		assert_int_equal(serial_link_run(&l, 10), 0);
	assert_int_equal(a.retry_ms[n0 + 1], SERIAL_BACKOFF_MAX_MS);
	assert_int_equal(l.backoff_ms, SERIAL_BACKOFF_MAX_MS);
	/* back: opened at the next attempt, the back-off starts over */
	int master = new_pty(link);
	l.retry_at_ns = 0;
	for (int t = 0; t < 500 && l.opens < 1; t += 10)
		assert_int_equal(serial_link_run(&l, 10), 0);
	assert_int_equal(l.opens, 1);
	assert_int_equal(l.backoff_ms, SERIAL_BACKOFF_MIN_MS);
	serial_link_close(&l);
	close(master);
	unlink(link);
}

static void test_port_left_dirty_is_reset(void **state)
{
	(void)state;
	int master, slave;
	char name[128];
	assert_int_equal(openpty(&master, &slave, name, NULL, NULL), 0);
	/* the last user's settings, and bytes waiting from before the open */
	struct termios t;
	assert_int_equal(tcgetattr(slave, &t), 0);
	cfmakeraw(&t);
	t.c_cflag |= CRTSCTS | CSTOPB;
	t.c_iflag |= IXOFF | IXANY;
	assert_int_equal(cfsetispeed(&t, B9600), 0);
	assert_int_equal(cfsetospeed(&t, B9600), 0);
	assert_int_equal(tcsetattr(slave, TCSANOW, &t), 0);
	assert_int_equal(write(master, "early", 5), 5);
	usleep(20000); /* through the pty into the slave's input queue */

	static struct seen s;
	memset(&s, 0, sizeof s);
	struct serial_link l;
	char err[SERIAL_ERR_MAX];
	assert_int_equal(serial_link_init(&l, name, 115200, on_bytes, on_event, &s, err), 0);
	assert_int_equal(s.opened, 1);
	struct termios got;
	assert_int_equal(tcgetattr(slave, &got), 0);
	assert_int_equal(cfgetispeed(&got), B115200);
	assert_int_equal(cfgetospeed(&got), B115200);
	assert_int_equal(got.c_cflag & (CSIZE | PARENB | CSTOPB | CRTSCTS), CS8);
	assert_int_equal(got.c_iflag & (IXON | IXOFF | IXANY), 0);
	assert_true(got.c_cflag & CLOCAL);
	assert_int_equal(write(master, "later", 5), 5);
	for (int k = 0; k < 200 && s.n < 10; k++)
		assert_int_equal(serial_link_run(&l, 10), 0);
	for (int k = 0; k < 5; k++) /* and nothing more comes */
		assert_int_equal(serial_link_run(&l, 10), 0);
	assert_int_equal(s.n, 10);
	assert_memory_equal(s.bytes, "earlylater", 10);
	serial_link_close(&l);
	close(slave);
	close(master);
}

static void test_refusals(void **state)
{
	(void)state;
	static struct seen s;
	struct serial_link l;
	char err[SERIAL_ERR_MAX];
	assert_int_equal(serial_link_init(&l, "/dev/null", 12345, on_bytes, on_event, &s, err), -1);
	assert_non_null(strstr(err, "12345 baud: not a supported rate"));
	assert_int_equal(serial_link_init(&l, "/dev/null", 9600, on_bytes, on_event, &s, err), 0);
	assert_int_equal(s.failed, 1);
	assert_non_null(strstr(s.last, "/dev/null: not a serial port"));
	serial_link_close(&l);
	assert_int_equal(serial_speed(115200), B115200);
	assert_int_equal(serial_speed(100), 0);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bytes_loss_and_reopen),
		cmocka_unit_test(test_reopen_backs_off),
		cmocka_unit_test(test_port_left_dirty_is_reset),
		cmocka_unit_test(test_refusals),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
