/*
 * servod_proc_rig.c - the servod process tests' rig (see servod_proc_rig.h).
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "drivers/can/can_hub.h"
#include "drivers/can/can_port.h"
#include "drivers/servo/drive_emu.h"
#include "shm/channels.h"
#include "tests/servod/servod_proc_rig.h"
#include "tests/testutil.h"

#ifndef SERVOD_BIN
#define SERVOD_BIN "build/bin/servod"
#endif

static struct can_hub hub;
static atomic_int hub_stop;

static void *hub_thread(void *arg)
{
	(void)arg;
	while (!atomic_load(&hub_stop))
		if (can_hub_run(&hub, 5) < 0)
			break;
	return NULL;
}

struct rig R;

void drive_send(void *arg, const struct can_frame *f)
{
	struct rig *r = arg;
	if (!r->port_open || can_port_send(&r->port, f) < 0)
		r->send_fail++;
}

static void collect(struct rig *r)
{
	while (r->err_fd >= 0) {
		char buf[4096];
		ssize_t n = read(r->err_fd, buf, sizeof buf);
		if (n <= 0) {
			if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
				close(r->err_fd);
				r->err_fd = -1;
			}
			break;
		}
		size_t room = sizeof r->err - 1 - r->nerr, k = (size_t)n < room ? (size_t)n : room;
		memcpy(r->err + r->nerr, buf, k);
		r->nerr += k;
		r->err[r->nerr] = '\0';
		if (getenv("SERVOD_TRACE"))
			fprintf(stderr, "%.*s", (int)n, buf);
	}
	if (r->pid > 0 && r->exit_status < 0) {
		int st;
		if (waitpid(r->pid, &st, WNOHANG) == r->pid)
			r->exit_status = st;
	}
}

static const char *child_notify; /* NOTIFY_SOCKET for the next child, or NULL */

pid_t spawn(const char *const *extra, int *fd)
{
	const char *argv[32] = { SERVOD_BIN };
	for (size_t i = 0; extra[i] && i < 30; i++)
		argv[i + 1] = extra[i];
	const struct tu_spawn_opts o = { .nonblock = true, .clean_notify = true,
					 .notify_socket = child_notify };
	return tu_spawn(argv, &o, fd);
}

/* One 1 ms step of the test's side of the bus. */
void step(struct rig *r)
{
	int64_t now = bus_now_ns();
	if (r->next_ns == 0 || r->next_ns < now - 100 * MS)
		r->next_ns = now;
	struct timespec ts = { .tv_sec = r->next_ns / 1000000000LL, .tv_nsec = r->next_ns % 1000000000LL };
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
	}
	r->next_ns += MS;
	now = bus_now_ns();
	struct can_frame f;
	int64_t t;
	while (r->port_open) {
		int rc = can_port_recv(&r->port, &f, &t);
		if (rc == 1) {
			drive_emu_rx(&r->d, &f, now);
		} else if (rc == -ENETDOWN) {
			continue; /* the interface went down: the drive's socket stays */
		} else if (rc == -ENODEV || rc == -ECONNRESET) {
			/* unregistered: the drive's node reconnects when it can */
			char err[CAN_PORT_ERR_MAX];
			can_port_close(&r->port);
			r->port_open = can_port_open(&r->port, r->ifname, NULL, 0, err) == 0;
		} else {
			assert_int_equal(rc, 0);
			break;
		}
	}
	if (!r->port_open) { /* after an unregistration: again next step */
		char err[CAN_PORT_ERR_MAX];
		r->port_open = can_port_open(&r->port, r->ifname, NULL, 0, err) == 0;
	}
	drive_emu_tick(&r->d, now, drive_emu_speed_cmd(&r->d));
	if (r->publishing) {
		struct ch_cmd_rec c = { .h.t_ns = now, .omega_cmd_rad_s = r->cmd_rad_s };
		bus_writer_publish(r->cmd_w, &c, now);
	}
	if (!r->servo)
		r->servo = bus_reader_open(r->inst, CH_SERVO, CH_TYPE_SERVO,
					   sizeof(struct ch_servo_rec), BUS_FROM_HEAD);
	struct ch_servo_rec s;
	uint64_t lost;
	while (r->servo && bus_reader_next(r->servo, &s, &lost) == 1) {
		r->last = s;
		r->nrec++;
	}
	while (r->notify_fd >= 0) {
		char buf[1024];
		ssize_t n = recv(r->notify_fd, buf, sizeof buf - 1, MSG_DONTWAIT);
		if (n <= 0)
			break;
		buf[n] = '\0';
		if (strstr(buf, "WATCHDOG=1"))
			r->watchdogs++;
		if (strstr(buf, "READY=1"))
			r->ready_seen = true;
		if (!strstr(buf, "WATCHDOG=1")) {
			int k = snprintf(r->notes + r->nnotes, sizeof r->notes - r->nnotes, "%s\n", buf);
			if (k > 0 && r->nnotes + (size_t)k < sizeof r->notes)
				r->nnotes += (size_t)k;
		}
	}
	collect(r);
}

void run_s(struct rig *r, double s)
{
	for (int64_t t0 = bus_now_ns(); bus_now_ns() - t0 < (int64_t)(s * 1e9);)
		step(r);
}

/* Steps until (flags & mask) == want; the seconds it took, or -1. */
double until_flags(struct rig *r, uint32_t mask, uint32_t want, double timeout_s)
{
	int64_t t0 = bus_now_ns();
	while (bus_now_ns() - t0 < (int64_t)(timeout_s * 1e9)) {
		step(r);
		if (r->nrec && (r->last.flags & mask) == want)
			return (double)(bus_now_ns() - t0) * 1e-9;
		assert_true(r->exit_status < 0);
	}
	return -1;
}

/* Opens the hub on its path, starts its thread and the test's drive's
 * port on it. */
static void hub_up(struct rig *r)
{
	char err[CAN_PORT_ERR_MAX];
	if (can_hub_open(&hub, r->hub_path, err) < 0)
		fail_msg("%s", err);
	atomic_store(&hub_stop, 0);
	assert_int_equal(pthread_create(&r->hub_th, NULL, hub_thread, NULL), 0);
	if (can_port_open(&r->port, r->ifname, NULL, 0, err) < 0)
		fail_msg("%s", err);
	r->port_open = true;
}


void rig_start(struct rig *r, const char *tag, const char *const *more)
{
	int notify_fd = r->notify_fd;
	char notify_path[sizeof r->notify_path];
	memcpy(notify_path, r->notify_path, sizeof notify_path);
	memset(r, 0, sizeof *r);
	r->notify_fd = notify_fd;
	memcpy(r->notify_path, notify_path, sizeof notify_path);
	child_notify = notify_fd >= 0 ? r->notify_path : NULL;
	r->started = true;
	r->err_fd = -1;
	r->exit_status = -1;
	snprintf(r->inst, sizeof r->inst, "%s", tu_instance(tag));
	tu_cleanup_channel(r->inst, CH_SERVO);
	tu_cleanup_channel(r->inst, CH_CMD);
	snprintf(r->hub_path, sizeof r->hub_path, "/tmp/rtrig-servod-hub.%d.%s", (int)getpid(), tag);
	snprintf(r->ifname, sizeof r->ifname, "hub:%s", r->hub_path);
	hub_up(r);
	const struct drive_emu_params dp = { .node = 1, .vel_lsb_rad_s = LSB, .heartbeat_ms = 100,
					     .tpdo_ms = 1 };
	drive_emu_init(&r->d, &dp, drive_send, r, bus_now_ns());
	struct bus_writer_opts wo = { .capacity = 1024, .gid = (gid_t)-1 };
	r->cmd_w = bus_writer_open(r->inst, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec), &wo);
	assert_non_null(r->cmd_w);
	char set_inst[64], set_if[128];
	snprintf(set_inst, sizeof set_inst, "bus.instance=%s", r->inst);
	snprintf(set_if, sizeof set_if, "servod.interface=%s", r->ifname);
	const char *argv[24] = { "-c", "config/sim.ini", "--set", set_inst, "--set", set_if };
	size_t n = 6;
	for (size_t i = 0; more && more[i] && n < 22; i++) {
		argv[n++] = "--set";
		argv[n++] = more[i];
	}
	argv[n] = NULL;
	r->pid = spawn(argv, &r->err_fd);
}

/* The hub goes away for gap_s (every client sees its socket closed) and
 * comes back on the same path; the test's drive reconnects at once. */
void rig_hub_restart(struct rig *r, double gap_s)
{
	atomic_store(&hub_stop, 1);
	assert_int_equal(pthread_join(r->hub_th, NULL), 0);
	r->hub_th = 0;
	can_hub_close(&hub);
	can_port_close(&r->port);
	r->port_open = false;
	run_s(r, gap_s);
	hub_up(r);
}

void rig_hub_down(bool down)
{
	can_hub_set_down(&hub, down);
}

void rig_hub_unregister(void)
{
	can_hub_unregister(&hub);
}

void rig_end(struct rig *r)
{
	if (!r->started)
		return;
	r->started = false;
	if (r->pid > 0 && r->exit_status < 0) {
		kill(r->pid, SIGKILL);
		(void)tu_wait_child(r->pid, 5000);
	}
	if (r->err_fd >= 0)
		close(r->err_fd);
	bus_reader_close(r->servo);
	bus_writer_close(r->cmd_w);
	if (r->port_open)
		can_port_close(&r->port);
	r->port_open = false;
	if (r->hub_th) {
		atomic_store(&hub_stop, 1);
		pthread_join(r->hub_th, NULL);
		can_hub_close(&hub);
	}
	unlink(r->hub_path);
	bus_unlink(r->inst, CH_SERVO);
	bus_unlink(r->inst, CH_CMD);
	if (r->notify_fd >= 0) {
		close(r->notify_fd);
		unlink(r->notify_path);
	}
	r->notify_fd = -1;
	child_notify = NULL;
}

/* SIGTERM, then steps until servod exits; its wait status. */
int rig_stop(struct rig *r, double timeout_s)
{
	assert_int_equal(kill(r->pid, SIGTERM), 0);
	int64_t t0 = bus_now_ns();
	while (r->exit_status < 0 && bus_now_ns() - t0 < (int64_t)(timeout_s * 1e9))
		step(r);
	/* the last lines, and the last frames: what servod sent before it
	 * exited (NMT pre-operational) may still be in the hub's thread when
	 * the exit is reaped, so the drive reads on for 50 ms at least */
	for (int i = 0; i < 100 && (i < 50 || r->err_fd >= 0); i++)
		step(r);
	return r->exit_status;
}

void bring_up(struct rig *r)
{
	double t = until_flags(r, CH_SERVO_ENABLED, CH_SERVO_ENABLED, 10.0);
	if (t < 0)
		fail_msg("servod did not enable the drive within 10 s:\n%s", r->err);
	assert_int_equal(r->d.state, CIA402_OPERATION_ENABLED);
	assert_int_equal(r->d.nmt, CO_STATE_OPERATIONAL);
	/* servod says so on stderr right after publishing the first enabled
	 * record: read on until the line is in (bounded), so a check of the
	 * message never races the record */
	int64_t end = bus_now_ns() + 2000000000LL;
	while (!strstr(r->err, "running: node") && bus_now_ns() < end && r->exit_status < 0)
		step(r);
}

/* Runs after every test, passed or failed: no child, hub, socket or segment left. */
int teardown(void **state)
{
	(void)state;
	rig_end(&R);
	return 0;
}
