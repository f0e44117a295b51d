/*
 * test_rtloopd_safety.c - the rtloop daemon's safety behaviour with the
 * harness playing the devices (rtd_harness.h):
 *  - a channel that stops (no record, no heartbeat) trips the rig with its
 *    stale cause, not before its staleness window and soon after it;
 *  - a driver flagging its own data bad (servo heartbeat lost or CAN bus
 *    off, loadcell stale or CAN bus off) trips with that channel's stale
 *    cause while the channel itself stays fresh;
 *  - a channel whose writer goes away (lock dropped) trips as dead, found
 *    by the non-real-time thread's lock check;
 *  - e-stop trips and latches: modes are refused, reset is refused while
 *    the trip sequence runs and accepted once the rig is at rest;
 *  - SIGTERM brings the rig to rest (idle: feed 0, top drive ramped down,
 *    not stopped dead), publishes it, exits 0 and removes the socket;
 *  - sd_notify: READY=1 once the cycle runs, WATCHDOG=1 while it runs.
 */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "tests/rtloopd/rtd_harness.h"
#include "tests/testutil.h"

static struct rtd H;

static int teardown(void **state)
{
	(void)state;
	rtd_end(&H);
	return 0;
}

/* The first ctl record of a trip, and the last one before it. */
static struct ch_ctl_rec trip_rec, before_trip;
static bool tripped_seen;

static void watch_trip(struct rtd *h, const struct ch_ctl_rec *r, void *arg)
{
	(void)h;
	(void)arg;
	if (!tripped_seen && r->safety != CTL_SAFETY_OK) {
		trip_rec = *r;
		tripped_seen = true;
	} else if (!tripped_seen) {
		before_trip = *r;
	}
}

static bool is_tripped(const struct rtd *h)
{
	(void)h;
	return tripped_seen;
}

static bool at_rest_tripped(const struct rtd *h)
{
	return h->ctl.safety == CTL_SAFETY_TRIPPED;
}

static void start_in_wob(const char *tag, const char *const *sets, size_t n)
{
	tripped_seen = false;
	rtd_start(&H, tag, 0.001 + 40e-6, 0.001, sets, n);
	H.on_ctl = watch_trip;
	rtd_ok(&H, "set wob_n=40");
	rtd_ok(&H, "mode wob");
	rtd_run(&H, 0.5);
	assert_int_equal(H.ctl.mode, CTL_MODE_WOB);
	assert_false(tripped_seen);
}

static void test_stopped_channel_trips_within_its_window(void **state)
{
	(void)state;
	const char *sets[] = { "rtloop.loadcell_stale_s=0.02" };
	start_in_wob("stale", sets, 1);
	struct bus_reader *lc = bus_reader_open(H.inst, CH_LOADCELL, CH_TYPE_LOADCELL,
						sizeof(struct ch_loadcell_rec), BUS_FROM_HEAD);
	assert_non_null(lc);
	H.silent[CTL_CHAN_LOADCELL] = true;
	rtd_step(&H);
	int64_t last_hb = bus_reader_heartbeat_ns(lc); /* the channel's last heartbeat */
	bus_reader_close(lc);
	assert_true(rtd_until(&H, is_tripped, 2.0));
	assert_int_equal(trip_rec.cause, CTL_CAUSE_STALE_LOADCELL);
	assert_int_equal((trip_rec.chan_fresh >> (2 * CTL_CHAN_LOADCELL)) & 3, CTL_STALE);
	int64_t after = trip_rec.h.t_ns - last_hb, fresh_until = before_trip.h.t_ns - last_hb;
	print_message("loadcell stopped: last fresh cycle %.2f ms after its last heartbeat, trip "
		      "at %.2f ms (window 20 ms)\n", (double)fresh_until * 1e-6, (double)after * 1e-6);
	/* exactly the rule: fresh while the heartbeat's age is within the
	 * window, stale (and tripped) in the first cycle beyond it */
	assert_true(fresh_until <= 20000000);
	assert_true(after > 20000000);
	assert_true(trip_rec.cycle == before_trip.cycle + 1);
	assert_true(after <= 20000000 + 100000000); /* and soon: scheduling slack only */
	assert_true(rtd_until(&H, at_rest_tripped, 10.0));
	assert_true(H.cmd.feed_m_s == 0 && H.cmd.omega_cmd_rad_s == 0);
	assert_non_null(strstr(rtd_stderr(&H), "TRIP"));
	assert_non_null(strstr(rtd_stderr(&H), "loadcell-stale"));
	/* the channel back: the trip can be reset, wob entered again */
	H.silent[CTL_CHAN_LOADCELL] = false;
	rtd_run(&H, 0.1);
	rtd_ok(&H, "reset");
	rtd_ok(&H, "mode wob");
	assert_int_equal(rtd_stop(&H, 15), 0);
}

static void test_driver_flags_trip_as_stale(void **state)
{
	(void)state;
	const struct {
		enum ctl_chan ch;
		uint32_t flag;
		enum ctl_cause cause;
		const char *name;
	} cases[] = {
		{ CTL_CHAN_SERVO, CH_SERVO_HEARTBEAT_LOST, CTL_CAUSE_STALE_SERVO, "servo heartbeat lost" },
		{ CTL_CHAN_SERVO, CH_SERVO_BUS_OFF, CTL_CAUSE_STALE_SERVO, "servo bus-off" },
		{ CTL_CHAN_LOADCELL, CH_LOADCELL_STALE, CTL_CAUSE_STALE_LOADCELL, "loadcell stale" },
		{ CTL_CHAN_LOADCELL, CH_LOADCELL_BUS_OFF, CTL_CAUSE_STALE_LOADCELL, "loadcell bus-off" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		start_in_wob("flag", NULL, 0);
		H.flags[cases[i].ch] = cases[i].flag;
		assert_true(rtd_until(&H, is_tripped, 2.0));
		print_message("%s: trip cause %d\n", cases[i].name, (int)trip_rec.cause);
		assert_int_equal(trip_rec.cause, cases[i].cause);
		assert_int_equal(rtd_stop(&H, 15), 0);
		rtd_end(&H);
	}
}

static void test_dead_writer_trips_as_dead(void **state)
{
	(void)state;
	const char *sets[] = { "rtloop.loadcell_stale_s=1" }; /* death must be found first */
	start_in_wob("dead", sets, 1);
	int64_t t_close = bus_now_ns();
	rtd_close_channel(&H, CTL_CHAN_LOADCELL);
	assert_true(rtd_until(&H, is_tripped, 2.0));
	double after = (double)(trip_rec.h.t_ns - t_close) * 1e-9;
	print_message("loadcell writer gone: trip %.1f ms later (lock checked every 20 ms)\n",
		      after * 1e3);
	assert_int_equal(trip_rec.cause, CTL_CAUSE_DEAD_LOADCELL);
	assert_true(after < 0.5);
	assert_true(rtd_until(&H, at_rest_tripped, 10.0));
	assert_non_null(strstr(rtd_stderr(&H), "channel loadcell: writer gone"));
	assert_int_equal(rtd_stop(&H, 15), 0);
}

static void test_estop_latches_until_reset(void **state)
{
	(void)state;
	start_in_wob("estop", NULL, 0);
	const char *r = rtd_ok(&H, "estop");
	assert_non_null(strstr(r, "e-stop"));
	assert_true(rtd_until(&H, is_tripped, 1.0));
	assert_int_equal(trip_rec.cause, CTL_CAUSE_ESTOP);
	assert_int_equal(trip_rec.mode, CTL_MODE_IDLE);
	assert_true(trip_rec.feed_m_s <= before_trip.feed_m_s);
	r = rtd_request(&H, "mode wob");
	assert_non_null(strstr(r, "error mode wob: tripped"));
	r = rtd_request(&H, "reset");
	assert_non_null(strstr(r, "error reset: sequence"));
	assert_int_not_equal(H.ctl.safety, CTL_SAFETY_OK);
	assert_true(rtd_until(&H, at_rest_tripped, 10.0));
	rtd_run(&H, 0.2);
	assert_int_equal(H.ctl.safety, CTL_SAFETY_TRIPPED); /* latched */
	assert_int_equal(H.ctl.cause, CTL_CAUSE_ESTOP);
	assert_true(H.cmd.feed_m_s == 0 && H.cmd.omega_cmd_rad_s == 0);
	r = rtd_ok(&H, "reset");
	assert_non_null(strstr(r, "trip reset"));
	rtd_run(&H, 0.01);
	assert_int_equal(H.ctl.safety, CTL_SAFETY_OK);
	assert_int_equal(H.ctl.trips, 1);
	rtd_ok(&H, "mode wob");
	rtd_run(&H, 0.05);
	assert_int_equal(H.ctl.mode, CTL_MODE_WOB);
	assert_int_equal(rtd_stop(&H, 15), 0);
}

/* cmd records during the stop */
static double omega_at_term, max_rate;
static int64_t t_prev;
static double w_prev;

static void watch_stop(struct rtd *h, const struct ch_ctl_rec *r, void *arg)
{
	(void)h;
	(void)arg;
	if (t_prev) {
		double dt = (double)(r->h.t_ns - t_prev) * 1e-9;
		max_rate = fmax(max_rate, fabs(r->omega_cmd_rad_s - w_prev) / dt);
	}
	t_prev = r->h.t_ns;
	w_prev = r->omega_cmd_rad_s;
}

static void test_sigterm_brings_the_rig_to_rest(void **state)
{
	(void)state;
	start_in_wob("term", NULL, 0);
	H.rock_rate_m_s = 2e-5;
	rtd_run(&H, 1.5); /* top drive at its set point (10.47 rad/s, ramp 10 rad/s^2) */
	omega_at_term = H.cmd.omega_cmd_rad_s;
	assert_true(omega_at_term > 10);
	H.on_ctl = watch_stop;
	int64_t t0 = bus_now_ns();
	int st = rtd_stop(&H, 15);
	double took = (double)(bus_now_ns() - t0) * 1e-9;
	print_message("SIGTERM at %.2f rad/s: exited after %.2f s\n", omega_at_term, took);
	if (st != 0)
		tu_print_text(stderr, rtd_stderr(&H));
	assert_int_equal(st, 0);
	rtd_step(&H);
	assert_int_equal(H.ctl.mode, CTL_MODE_IDLE); /* the last record published */
	assert_true(H.ctl.feed_m_s == 0 && H.ctl.omega_cmd_rad_s == 0);
	assert_true(H.cmd.mode == CTL_MODE_IDLE && H.cmd.feed_m_s == 0 && H.cmd.omega_cmd_rad_s == 0);
	assert_true(took >= omega_at_term / 10.0 * 0.9); /* ramped, not stopped dead */
	assert_true(max_rate <= 10.0 * 1.000001);
	assert_non_null(strstr(rtd_stderr(&H), "at rest"));
	assert_int_equal(access(H.sock, F_OK), -1); /* socket removed */
}

static void test_sd_notify_ready_and_watchdog(void **state)
{
	(void)state;
	char path[108];
	snprintf(path, sizeof path, "/tmp/rtd-notify.%d", (int)getpid());
	unlink(path);
	int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
	assert_true(fd >= 0);
	struct sockaddr_un a = { .sun_family = AF_UNIX };
	snprintf(a.sun_path, sizeof a.sun_path, "%s", path);
	assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof a), 0);
	setenv("NOTIFY_SOCKET", path, 1);
	setenv("WATCHDOG_USEC", "200000", 1);
	rtd_start(&H, "notify", 0.001, 0.002, NULL, 0);
	unsetenv("NOTIFY_SOCKET");
	unsetenv("WATCHDOG_USEC");
	int ready = 0, kicks = 0, ready_after_cycle = 0;
	for (int i = 0; i < 600; i++) { /* 0.6 s */
		char msg[1024];
		ssize_t n;
		while ((n = recv(fd, msg, sizeof msg - 1, 0)) > 0) {
			msg[n] = '\0';
			if (strstr(msg, "READY=1")) {
				ready++;
				ready_after_cycle = H.nctl > 0;
			}
			kicks += strstr(msg, "WATCHDOG=1") != NULL;
		}
		rtd_step(&H);
	}
	close(fd);
	unlink(path);
	print_message("READY=1 x%d, WATCHDOG=1 x%d in 0.6 s (WATCHDOG_USEC 200 ms)\n", ready, kicks);
	assert_int_equal(ready, 1);
	assert_true(ready_after_cycle);
	assert_true(kicks >= 6); /* one per 50 ms while the cycle advances */
	assert_int_equal(rtd_stop(&H, 15), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_stopped_channel_trips_within_its_window, teardown),
		cmocka_unit_test_teardown(test_driver_flags_trip_as_stale, teardown),
		cmocka_unit_test_teardown(test_dead_writer_trips_as_dead, teardown),
		cmocka_unit_test_teardown(test_estop_latches_until_reset, teardown),
		cmocka_unit_test_teardown(test_sigterm_brings_the_rig_to_rest, teardown),
		cmocka_unit_test_teardown(test_sd_notify_ready_and_watchdog, teardown),
	};
	tu_filter_from_env();
	rtd_realtime(60);
	return cmocka_run_group_tests(tests, NULL, NULL);
}
