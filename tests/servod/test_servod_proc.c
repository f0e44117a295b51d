/*
 * test_servod_proc.c - build/bin/servod as a process on a CAN hub (a thread
 * of this test, as rigsim runs it), with the drive played by this process
 * through drive_emu as another hub client (an ideal motor: its speed is the
 * drive's demand), and rtloop's cmd channel published here, on a private
 * bus instance (servod_proc_rig.h; its faults: test_servod_proc_faults).
 * servod brings the drive from switch-on-disabled to operation enabled,
 * follows the command with its ramp, ramps down on a stale command, and on
 * SIGTERM ramps down, disables the drive and exits 0; sd_notify: STATUS
 * while bringing the drive up, READY=1 once enabled, WATCHDOG=1 while it
 * runs, STOPPING=1; a bad configuration exits 2 with file:line; a SocketCAN
 * interface on a kernel without CAN exits 1 with the fix.
 * Timing is judged with generous bounds (a shared, noisy 2-core machine).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <linux/can/raw.h>

#include "drivers/servo/drive_emu.h"
#include "shm/channels.h"
#include "tests/servod/servod_proc_rig.h"
#include "tests/testutil.h"

static void test_bring_up_follow_stale_and_stop(void **state)
{
	(void)state;
	struct rig *r = &R;
	rig_start(r, "sv1", NULL);
	/* switch-on-disabled at first */
	assert_int_equal(r->d.state, CIA402_SWITCH_ON_DISABLED);
	bring_up(r);
	assert_int_equal(r->d.heartbeat_ms, 100);
	assert_int_equal(r->d.tpdo_ms, 1);
	assert_int_equal(r->d.mode, CIA402_MODE_PROFILE_VELOCITY);
	assert_int_equal(r->last.cia402_state, CIA402_OPERATION_ENABLED);
	assert_int_equal(r->last.statusword, 0x0237);
	assert_true(r->last.flags & CH_SERVO_CMD_STALE); /* no cmd record yet */
	assert_non_null(strstr(r->err, "running: node 1 operation enabled"));

	/* follow 10 rad/s at 50 rad/s^2: 0.2 s of ramp */
	r->cmd_rad_s = 10.0;
	r->publishing = true;
	int64_t t0 = bus_now_ns();
	double mid = NAN;
	while (bus_now_ns() - t0 < 3 * 1000 * MS) {
		step(r);
		if (isnan(mid) && r->last.omega1_cmd_rad_s >= 5.0)
			mid = (double)(bus_now_ns() - t0) * 1e-9;
		if (r->last.omega1_cmd_rad_s >= 10.0 && fabs(r->last.omega1_rad_s - 10.0) < LSB)
			break;
	}
	double full = (double)(bus_now_ns() - t0) * 1e-9;
	fprintf(stderr, "# ramp to 10 rad/s: half at %.3f s, velocity actual there at %.3f s\n",
		mid, full);
	assert_true(mid >= 0.08 && mid <= 0.6);
	assert_true(full >= 0.18 && full <= 1.0);
	run_s(r, 0.1);
	assert_int_equal(r->d.target_vel, (int32_t)lround(10.0 / LSB));
	assert_float_equal(r->last.omega1_rad_s, 10.0, LSB);
	assert_int_equal(r->last.flags, CH_SERVO_ENABLED);

	/* stale cmd: ramp down at 10 rad/s^2 on servod's authority */
	r->publishing = false;
	double t = until_flags(r, CH_SERVO_CMD_STALE, CH_SERVO_CMD_STALE, 2.0);
	assert_true(t >= 0.03 && t <= 0.5);
	t0 = bus_now_ns();
	double prev = r->last.omega1_cmd_rad_s;
	bool monotonic = true;
	while (r->last.omega1_cmd_rad_s > 0 && bus_now_ns() - t0 < 5 * 1000 * MS) {
		step(r);
		if (r->last.omega1_cmd_rad_s > prev)
			monotonic = false;
		prev = r->last.omega1_cmd_rad_s;
	}
	double down = (double)(bus_now_ns() - t0) * 1e-9;
	fprintf(stderr, "# stale cmd: flagged after %.3f s, at 0 after a further %.3f s\n", t, down);
	assert_true(monotonic);
	assert_true(down >= 0.8 && down <= 2.0);
	assert_true(r->last.omega1_cmd_rad_s == 0.0);
	assert_true(r->last.flags & CH_SERVO_ENABLED);

	/* SIGTERM while turning: ramp down, shutdown, pre-operational, exit 0 */
	r->publishing = true;
	run_s(r, 0.5);
	assert_float_equal(r->last.omega1_cmd_rad_s, 10.0, 1e-9);
	int st = rig_stop(r, 10.0);
	if (!(WIFEXITED(st) && WEXITSTATUS(st) == 0))
		fail_msg("servod's exit status 0x%x:\n%s", st, r->err);
	assert_int_equal(r->d.state, CIA402_READY);
	assert_int_equal(r->d.nmt, CO_STATE_PREOP);
	assert_true(r->last.omega1_cmd_rad_s == 0.0);
	assert_non_null(strstr(r->err, "at rest, drive disabled (shutdown)"));
	rig_end(r);
}

static void test_sd_notify(void **state)
{
	(void)state;
	struct rig *r = &R;
	snprintf(r->notify_path, sizeof r->notify_path, "/tmp/rtrig-servod-notify.%d", (int)getpid());
	unlink(r->notify_path);
	r->notify_fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	assert_true(r->notify_fd >= 0);
	struct sockaddr_un a = { .sun_family = AF_UNIX };
	size_t len = strlen(r->notify_path);
	assert_true(len < sizeof a.sun_path);
	memcpy(a.sun_path, r->notify_path, len + 1);
	assert_int_equal(bind(r->notify_fd, (struct sockaddr *)&a, sizeof a), 0);
	rig_start(r, "sv4", NULL);
	bring_up(r);
	run_s(r, 1.0);
	/* STATUS while bringing the drive up, READY=1 once it is operation enabled */
	const char *ready = strstr(r->notes, "READY=1");
	const char *bringing = strstr(r->notes, "STATUS=bringing up node 1");
	const char *configuring = strstr(r->notes, "STATUS=node 1: configuring the drive by SDO");
	if (!ready || !bringing || !configuring)
		fail_msg("notifications:\n%s", r->notes);
	assert_true(bringing < configuring && configuring < ready);
	assert_non_null(strstr(ready, "operation enabled"));
	assert_true(r->ready_seen);
	fprintf(stderr, "# sd_notify: %llu WATCHDOG=1 in the first ~1 s after READY (200 ms watchdog)\n",
		(unsigned long long)r->watchdogs);
	assert_true(r->watchdogs >= 4);
	uint64_t w = r->watchdogs;
	run_s(r, 0.5);
	assert_true(r->watchdogs >= w + 2); /* it goes on while the loop turns */
	assert_int_equal(rig_stop(r, 10.0) >> 8, 0);
	assert_non_null(strstr(r->notes, "STOPPING=1"));
	rig_end(r);
}

static void test_bad_config(void **state)
{
	(void)state;
	char out[8192];
	char path[64];
	snprintf(path, sizeof path, "/tmp/rtrig-servod-bad.%d.ini", (int)getpid());
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs("[servod]\nnode = 1\nheartbeat_ms = fast\n", f);
	assert_int_equal(fclose(f), 0);
	const char *argv1[] = { "-c", path, NULL };
	int fd, st;
	pid_t pid = spawn(argv1, &fd);
	st = tu_wait_child(pid, 10000);
	ssize_t n = read(fd, out, sizeof out - 1);
	out[n > 0 ? n : 0] = '\0';
	close(fd);
	unlink(path);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
	char want[96];
	snprintf(want, sizeof want, "servod: %s:3: servod.heartbeat_ms", path);
	if (!strstr(out, want))
		fail_msg("expected \"%s\" in:\n%s", want, out);
	/* a cross-key problem and an out-of-range override */
	const char *argv2[] = { "-c", "config/sim.ini", "--set", "servod.heartbeat_timeout_s=0.1", NULL };
	pid = spawn(argv2, &fd);
	st = tu_wait_child(pid, 10000);
	n = read(fd, out, sizeof out - 1);
	out[n > 0 ? n : 0] = '\0';
	close(fd);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
	assert_non_null(strstr(out, "servod.heartbeat_timeout_s: must be at least 1.5"));
	const char *argv3[] = { "-c", "config/sim.ini", "--set", "servod.node=128", NULL };
	pid = spawn(argv3, &fd);
	st = tu_wait_child(pid, 10000);
	n = read(fd, out, sizeof out - 1);
	out[n > 0 ? n : 0] = '\0';
	close(fd);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
	assert_non_null(strstr(out, "servod.node"));
}

/* A SocketCAN interface where the kernel has no CAN: exit 1 with the fix
 * (where it has CAN, the interface would be opened: skipped, said why). */
static void test_kernel_without_can(void **state)
{
	(void)state;
	int probe = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
	if (probe >= 0) {
		close(probe);
		fprintf(stderr, "# skipped: this kernel has CAN sockets (servod would open can0)\n");
		skip();
	}
	assert_int_equal(errno, EAFNOSUPPORT);
	char set_inst[64];
	snprintf(set_inst, sizeof set_inst, "bus.instance=%s", tu_instance("sv5"));
	const char *argv[] = { "-c", "config/sim.ini", "--set", set_inst, "--set",
			       "servod.interface=can0", NULL };
	int fd;
	pid_t pid = spawn(argv, &fd);
	int st = tu_wait_child(pid, 10000);
	char out[4096];
	ssize_t n = read(fd, out, sizeof out - 1);
	out[n > 0 ? n : 0] = '\0';
	close(fd);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 1);
	assert_non_null(strstr(out, "this kernel has no CAN sockets"));
	assert_non_null(strstr(out, "servod.interface = hub:PATH"));
}

int main(void)
{
	R.notify_fd = -1;
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_bring_up_follow_stale_and_stop, teardown),
		cmocka_unit_test_teardown(test_sd_notify, teardown),
		cmocka_unit_test_teardown(test_bad_config, teardown),
		cmocka_unit_test_teardown(test_kernel_without_can, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
