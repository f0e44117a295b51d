/*
 * xbeed_proc_fx.c - the xbeed child-process fixture (see xbeed_proc_fx.h).
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include "tests/testutil.h"
#include "tests/xbeed/xbeed_proc_fx.h"

struct fx fx;

int xbp_setup(void **state)
{
	(void)state;
	memset(&fx, 0, sizeof fx);
	fx.master = fx.slave = fx.notify_fd = -1;
	snprintf(fx.dir, sizeof fx.dir, "/tmp/rtrig-xbeed.XXXXXX");
	assert_non_null(mkdtemp(fx.dir));
	snprintf(fx.link, sizeof fx.link, "%s/ttyXBEE", fx.dir);
	snprintf(fx.log, sizeof fx.log, "%s/xbeed.log", fx.dir);
	snprintf(fx.ini, sizeof fx.ini, "%s/bad.ini", fx.dir);
	snprintf(fx.sock, sizeof fx.sock, "%s/notify", fx.dir);
	fx.inst = tu_instance("xbd");
	tu_cleanup_channel(fx.inst, CH_XBEE);
	return 0;
}

int xbp_teardown(void **state)
{
	(void)state;
	if (fx.pid > 0) {
		kill(fx.pid, SIGKILL);
		waitpid(fx.pid, NULL, 0);
	}
	if (fx.r)
		bus_reader_close(fx.r);
	if (fx.master >= 0)
		close(fx.master);
	if (fx.slave >= 0)
		close(fx.slave);
	unlink(fx.link);
	unlink(fx.log);
	unlink(fx.ini);
	if (fx.notify_fd >= 0)
		close(fx.notify_fd);
	unlink(fx.sock);
	rmdir(fx.dir);
	bus_unlink(fx.inst, CH_XBEE);
	return 0;
}

/* A new pty, its slave raw and held open (so what the test writes before
 * xbeed opens it waits, unmangled, in the line discipline), then the symlink
 * xbeed.device names. */
void pty_plug(void)
{
	fx.master = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
	assert_true(fx.master >= 0);
	assert_int_equal(grantpt(fx.master), 0);
	assert_int_equal(unlockpt(fx.master), 0);
	char name[128];
	assert_int_equal(ptsname_r(fx.master, name, sizeof name), 0);
	fx.slave = open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
	assert_true(fx.slave >= 0);
	struct termios t;
	assert_int_equal(tcgetattr(fx.slave, &t), 0);
	cfmakeraw(&t);
	assert_int_equal(tcsetattr(fx.slave, TCSANOW, &t), 0);
	assert_int_equal(symlink(name, fx.link), 0);
}

/* The adapter unplugged: the pty gone and its name with it. */
void pty_unplug(void)
{
	assert_int_equal(close(fx.master), 0);
	assert_int_equal(close(fx.slave), 0);
	fx.master = fx.slave = -1;
	assert_int_equal(unlink(fx.link), 0);
}

const char *log_text(void)
{
	return tu_file_text(fx.log);
}

bool log_has(const char *what, int timeout_ms)
{
	return tu_file_has(fx.log, "xbeed", what, timeout_ms);
}

/* Starts xbeed on config/sim.ini with the test's device, instance and
 * no-data time, its stderr in the log; attaches the reader. */
void start_xbeed(void)
{
	char dev[160], inst[64];
	snprintf(dev, sizeof dev, "xbeed.device=%s", fx.link);
	snprintf(inst, sizeof inst, "bus.instance=%s", fx.inst);
	const struct tu_spawn_opts o = { .log_path = fx.log, .stderr_only = true,
					 .clean_notify = true,
					 .notify_socket = fx.notify_fd >= 0 ? fx.sock : NULL };
	fx.pid = tu_spawn((const char *[]){ XBEED_BIN, "-c", "config/sim.ini", "--set", dev,
					    "--set", inst, "--set", "xbeed.no_data_s=" NO_DATA_S,
					    "--set", "xbeed.api_mode=2", NULL },
			  &o, NULL);
	for (int t = 0; t < WAIT_MS && !fx.r; t += 5) {
		fx.r = bus_reader_open(fx.inst, CH_XBEE, CH_TYPE_XBEE, sizeof(struct ch_xbee_rec),
				       BUS_FROM_OLDEST);
		if (!fx.r) {
			assert_true(errno == ENOENT || errno == EAGAIN);
			assert_int_equal(waitpid(fx.pid, NULL, WNOHANG), 0); /* still running */
			tu_sleep_ms(5);
		}
	}
	assert_non_null(fx.r);
	assert_true(log_has("I/O loop running", WAIT_MS));
}

void stop_xbeed(void)
{
	assert_int_equal(kill(fx.pid, SIGTERM), 0);
	int st = tu_wait_child(fx.pid, WAIT_MS);
	fx.pid = 0;
	assert_true(st != -1 && WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 0);
	assert_non_null(strstr(log_text(), "stopping"));
}

/* The next record within timeout_ms; 1, or 0 on timeout. Records are never
 * lost to lapping here (the ring holds far more than a test sends). */
int next_rec(struct ch_xbee_rec *rec, int timeout_ms)
{
	for (int t = 0; t <= timeout_ms; t++) {
		uint64_t lost = 0;
		int rc = bus_reader_next(fx.r, rec, &lost);
		assert_int_equal(lost, 0);
		if (rc == 1)
			return 1;
		tu_sleep_ms(1);
	}
	return 0;
}

/* The next sample record (skipping and counting NO_DATA records, which a
 * slow turn of this machine may put between two writes: they must carry
 * the last sample's values). */
void next_sample(struct ch_xbee_rec *rec, const struct ch_xbee_rec *prev)
{
	for (;;) {
		assert_int_equal(next_rec(rec, WAIT_MS), 1);
		if (rec->link_state == CH_XBEE_LINK_UP)
			return;
		assert_int_equal(rec->link_state, CH_XBEE_LINK_NO_DATA);
		if (prev)
			assert_int_equal(rec->sample_counter, prev->sample_counter);
		fx.seen_no_data++;
	}
}

void send_stream(const struct xbt_stream *s)
{
	tu_write_all(fx.master, s->b, s->n);
}
