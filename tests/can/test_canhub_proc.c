/*
 * test_canhub_proc.c - the canhub program (build/bin/canhub PATH) as a
 * process: it listens once started, relays a frame between two ports of
 * the drivers' own transport (hub:PATH), refuses a second canhub on the
 * same live path (exit 1, the path, the first's pid and the fix named)
 * without disturbing the first, and on SIGTERM exits 0, removes its socket
 * and its lock file and prints what it relayed; the socket and lock file
 * left by a hub killed with SIGKILL are taken over by the next one; a path
 * that is not a socket is refused, not removed. Bad command lines: test_cli_abuse.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "drivers/can/can_port.h"
#include "tests/testutil.h"
#include "tests/can/can_testlib.h"

#ifndef CANHUB_BIN
#error "tests/can/can_tests.mk passes CANHUB_BIN"
#endif

static char path[96], ifname[112], logp[112];

static pid_t start_hub(const char *log)
{
	const char *argv[] = { CANHUB_BIN, path, NULL };
	const struct tu_spawn_opts o = { .log_path = log };
	return tu_spawn(argv, &o, NULL);
}

/* Waits (bounded, 5 s) until a port opens on the hub. */
static void open_port_wait(struct can_port *p)
{
	char err[CAN_PORT_ERR_MAX];
	for (int i = 0; i < 500; i++) {
		if (can_port_open(p, ifname, NULL, 0, err) == 0)
			return;
		tu_sleep_ms(10);
	}
	fail_msg("no port on %s after 5 s: %s", ifname, err);
}

static void test_relays_refuses_a_second_and_cleans_up(void **state)
{
	(void)state;
	snprintf(path, sizeof path, "/tmp/rtrig-canhub-proc.%d", (int)getpid());
	snprintf(ifname, sizeof ifname, "hub:%s", path);
	snprintf(logp, sizeof logp, "%s.log", path);
	unlink(path);
	pid_t hub = start_hub(logp);
	struct can_port a, b;
	open_port_wait(&a);
	open_port_wait(&b);
	const struct can_frame f = { .can_id = 0x181, .len = 3, .data = { 1, 2, 3 } };
	struct can_frame g;
	int64_t t;
	/* a frame sent before the hub has taken b in reaches nobody: sent
	 * again until b has one (bounded: ct_recv_wait waits 2 s a time) */
	int got = 0;
	for (int i = 0; i < 5 && got != 1; i++) {
		assert_int_equal(can_port_send(&a, &f), 0);
		got = ct_recv_wait(&b, &g, &t);
	}
	assert_int_equal(got, 1);
	assert_int_equal(g.can_id, 0x181);
	assert_memory_equal(g.data, f.data, 3);

	/* a second hub on the live path: refused, the first untouched */
	char log2[128];
	snprintf(log2, sizeof log2, "%s.2.log", path);
	pid_t second = start_hub(log2);
	int st = tu_wait_child(second, 5000);
	assert_true(WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 1);
	const char *why = tu_file_text(log2);
	char pidtext[32];
	snprintf(pidtext, sizeof pidtext, "(pid %d)", (int)hub);
	if (!strstr(why, "another hub") || !strstr(why, pidtext) || !strstr(why, path))
		fail_msg("second canhub said: %s", why);
	assert_int_equal(can_port_send(&b, &f), 0);
	assert_int_equal(ct_recv_wait(&a, &g, &t), 1);
	assert_int_equal(g.can_id, 0x181);
	can_port_close(&a);
	can_port_close(&b);

	/* SIGTERM: exit 0, the socket gone, the frames counted */
	assert_int_equal(kill(hub, SIGTERM), 0);
	st = tu_wait_child(hub, 5000);
	assert_true(WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 0);
	struct stat sb;
	assert_int_equal(lstat(path, &sb), -1);
	assert_int_equal(errno, ENOENT);
	char lockp[128];
	snprintf(lockp, sizeof lockp, "%s.lock", path);
	assert_int_equal(lstat(lockp, &sb), -1); /* its lock file too */
	const char *sum = strstr(tu_file_text(logp), "canhub: ");
	unsigned long long relayed = 0, dropped = 1;
	if (!sum || sscanf(sum, "canhub: %llu frames relayed, %llu dropped", &relayed, &dropped) != 2 ||
	    relayed < 2 || dropped != 0)
		fail_msg("canhub's summary: %s", tu_file_text(logp));

	/* killed, it leaves its socket; the next hub replaces it */
	hub = start_hub(logp);
	open_port_wait(&a);
	can_port_close(&a);
	assert_int_equal(kill(hub, SIGKILL), 0);
	tu_wait_child(hub, 5000);
	assert_int_equal(lstat(path, &sb), 0);
	assert_true(S_ISSOCK(sb.st_mode));
	assert_int_equal(lstat(lockp, &sb), 0); /* left, but no longer locked */
	hub = start_hub(logp);
	open_port_wait(&a);
	can_port_close(&a);
	assert_int_equal(kill(hub, SIGTERM), 0);
	st = tu_wait_child(hub, 5000);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	/* a regular file where the socket would go: refused, left alone */
	FILE *reg = fopen(path, "w");
	assert_non_null(reg);
	assert_int_equal(fclose(reg), 0);
	pid_t third = start_hub(log2);
	st = tu_wait_child(third, 5000);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 1);
	assert_non_null(strstr(tu_file_text(log2), "exists and is not a socket"));
	assert_int_equal(lstat(path, &sb), 0);
	assert_true(S_ISREG(sb.st_mode));
	unlink(path);
	unlink(logp);
	unlink(log2);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_relays_refuses_a_second_and_cleans_up),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
