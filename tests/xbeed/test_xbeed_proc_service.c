/*
 * test_xbeed_proc_service.c - the xbeed daemon as a child process (the
 * fixture: xbeed_proc_fx.h, a pty for the XBee's adapter and a bus instance
 * of the test's own), as a service manager sees it (its data path and
 * device are test_xbeed_proc.c):
 *  - sd_notify: READY=1 even before the device is there, STATUS on link
 *    changes, WATCHDOG=1 while the loop turns, STOPPING=1;
 *  - memory that cannot be locked: a warning, or exit 2 with
 *    xbeed.refuse_degraded; SIGINT stops it like SIGTERM;
 *  - a bad configuration: exit 2 with "xbeed: FILE:LINE: key: problem".
 * Timing is only bounded generously (a shared 2-core machine). Every test
 * removes its files, its child and its segment.
 */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include "drivers/xbee/xbee_rx.h"
#include "shm/bus.h"
#include "shm/channels.h"
#include "tests/testutil.h"
#include "tests/xbeed/xbeed_proc_fx.h"
#include "tests/xbeed/xbeed_testlib.h"

/* The next sd_notify datagram within timeout_ms (NUL-terminated in buf), or
 * NULL. */
static const char *next_notify(char *buf, size_t cap, int timeout_ms)
{
	struct pollfd p = { .fd = fx.notify_fd, .events = POLLIN };
	if (poll(&p, 1, timeout_ms) != 1)
		return NULL;
	ssize_t n = recv(fx.notify_fd, buf, cap - 1, 0);
	assert_true(n >= 0);
	buf[n] = '\0';
	return buf;
}

static char notified[1024]; /* the datagram notify_until() matched */

/* Waits for a datagram containing want (kept in notified), counting
 * WATCHDOG=1 on the way. */
static bool notify_until(const char *want, int timeout_ms, int *watchdogs)
{
	char *buf = notified;
	const size_t cap = sizeof notified;
	int64_t end = bus_now_ns() + (int64_t)timeout_ms * 1000000;
	while (bus_now_ns() < end) {
		if (!next_notify(buf, cap, 50))
			continue;
		if (strstr(buf, "WATCHDOG=1"))
			(*watchdogs)++;
		if (strstr(buf, want))
			return true;
	}
	fprintf(stderr, "no sd_notify message with \"%s\"; xbeed's log:\n%s", want, log_text());
	return false;
}

static void test_sd_notify(void **state)
{
	(void)state;
	fx.notify_fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	assert_true(fx.notify_fd >= 0);
	struct sockaddr_un a = { .sun_family = AF_UNIX };
	snprintf(a.sun_path, sizeof a.sun_path, "%s", fx.sock);
	assert_int_equal(bind(fx.notify_fd, (struct sockaddr *)&a, sizeof a), 0);
	start_xbeed(); /* no device yet: READY all the same, and STATUS says so */
	int wd = 0;
	assert_true(notify_until("READY=1", WAIT_MS, &wd));
	assert_non_null(strstr(notified, "STATUS=I/O loop running"));
	assert_non_null(strstr(notified, "not there yet"));
	pty_plug();
	assert_true(notify_until("waiting for samples", WAIT_MS, &wd));
	assert_non_null(strstr(notified, "STATUS="));
	static struct xbt_stream s;
	s.n = 0;
	xbt_put_sample(&s, 2, XB_RX_64, 7);
	send_stream(&s);
	assert_true(notify_until("receiving samples", WAIT_MS, &wd));
	pty_unplug();
	assert_true(notify_until("device lost", WAIT_MS, &wd));
	/* the loop turns while the device is gone: the watchdog is fed */
	wd = 0;
	char buf[1024];
	int64_t t0 = bus_now_ns();
	while (bus_now_ns() - t0 < 1000 * 1000000LL)
		if (next_notify(buf, sizeof buf, 50) && strstr(buf, "WATCHDOG=1"))
			wd++;
	assert_true(wd >= 2); /* every 50 ms nominally; 2 in a second is generous */
	assert_int_equal(kill(fx.pid, SIGTERM), 0);
	assert_true(notify_until("STOPPING=1", WAIT_MS, &wd));
	int st = tu_wait_child(fx.pid, WAIT_MS);
	fx.pid = 0;
	assert_true(st != -1 && WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 0);
}

/* Without CAP_IPC_LOCK and with a finite RLIMIT_MEMLOCK (setpriv, prlimit)
 * memory cannot be locked: a warning and a run, or with
 * xbeed.refuse_degraded exit 2 before anything is created. SIGINT stops it
 * like SIGTERM. */
static void test_degraded(void **state)
{
	(void)state;
	const char *wrap = tu_no_memlock_prefix();
	if (!wrap) {
		skip();
		return;
	}
	char sets[512];
	snprintf(sets, sizeof sets, "--set bus.instance=%s --set xbeed.device=%s", fx.inst, fx.link);
	tu_check_refuses_degraded(wrap, "xbeed", XBEED_BIN, sets);
	assert_null(bus_reader_open(fx.inst, CH_XBEE, CH_TYPE_XBEE, sizeof(struct ch_xbee_rec),
				    BUS_FROM_HEAD));
	assert_int_equal(errno, ENOENT);
	tu_check_runs_degraded(wrap, "xbeed", XBEED_BIN, sets, "INT", "Interrupt");
}

/* Runs xbeed with args, stderr captured; returns its output (freed by the
 * caller) and its exit status. */
static char *run_xbeed(const char *args, int *status)
{
	char cmd[1024];
	/* bounded: a refusal that did not happen must not hang the test */
	snprintf(cmd, sizeof cmd, "timeout -s KILL 10 %s %s 2>&1", XBEED_BIN, args);
	return tu_run(cmd, status);
}

static void write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	assert_true(fputs(text, f) >= 0);
	assert_int_equal(fclose(f), 0);
}

static void expect_refusal(const char *args, const char *want)
{
	int st;
	char *out = run_xbeed(args, &st);
	if (st != 2 || !strstr(out, want))
		fprintf(stderr, "xbeed %s: status %d, output:\n%s(wanted \"%s\")\n", args, st, out,
			want);
	assert_int_equal(st, 2);
	assert_non_null(strstr(out, want));
	free(out);
}

static void test_bad_config_exits_2(void **state)
{
	(void)state;
	char args[512], want[256];
	write_file(fx.ini, "[xbeed]\nbaud = 115200\napi_mode = 3\n");
	snprintf(args, sizeof args, "-c %s --set bus.instance=%s", fx.ini, fx.inst);
	snprintf(want, sizeof want, "xbeed: %s:3: xbeed.api_mode:", fx.ini);
	expect_refusal(args, want);

	write_file(fx.ini, "[xbeed]\nno_such_key = 1\n");
	snprintf(want, sizeof want, "xbeed: %s:2: xbeed.no_such_key:", fx.ini);
	expect_refusal(args, want);

	write_file(fx.ini, "[xbeed]\nbaud = 115201\n"); /* in range, but no termios speed */
	snprintf(want, sizeof want, "xbeed: %s:2: xbeed.baud:", fx.ini);
	expect_refusal(args, want);

	const char *c = "-c config/sim.ini --set bus.instance=";
	snprintf(args, sizeof args, "%s%s --set xbeed.capacity=1000", c, fx.inst);
	expect_refusal(args, "xbeed: config/sim.ini: xbeed.capacity: must be a power of two");
	snprintf(args, sizeof args, "%s%s --set xbeed.no_data_s=x", c, fx.inst);
	expect_refusal(args, "xbeed: --set xbeed.no_data_s:");
	snprintf(args, sizeof args, "%s%s --set bus.group=no-such-group-xbeed", c, fx.inst);
	expect_refusal(args, "xbeed: config/sim.ini: bus.group: no group \"no-such-group-xbeed\"");
	expect_refusal("-c config/sim.ini --set bus.instance=bad/name", "bus.instance");
	expect_refusal("", "-c FILE is required");
	snprintf(args, sizeof args, "%s%s extra", c, fx.inst);
	expect_refusal(args, "unexpected argument");
	snprintf(args, sizeof args, "%s%s --bogus", c, fx.inst);
	expect_refusal(args, "usage: xbeed");
	/* nothing was created by a refused start */
	assert_null(bus_reader_open(fx.inst, CH_XBEE, CH_TYPE_XBEE, sizeof(struct ch_xbee_rec),
				    BUS_FROM_HEAD));
	assert_int_equal(errno, ENOENT);

	int st;
	char *out = run_xbeed("--help", &st);
	assert_int_equal(st, 0);
	assert_non_null(strstr(out, "usage: xbeed"));
	free(out);
	out = run_xbeed("--dump-config -c config/sim.ini --set xbeed.baud=9600", &st);
	assert_int_equal(st, 0);
	assert_non_null(strstr(out, "[xbeed]"));
	assert_non_null(strstr(out, "baud = 9600"));
	free(out);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_sd_notify, xbp_setup, xbp_teardown),
		cmocka_unit_test_setup_teardown(test_degraded, xbp_setup, xbp_teardown),
		cmocka_unit_test_setup_teardown(test_bad_config_exits_2, xbp_setup, xbp_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
