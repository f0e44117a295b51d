/*
 * test_bus_rt.c - proof that the bus's real-time calls make no system call
 * and allocate nothing: a child process enters seccomp strict mode (any
 * system call but read, write, _exit and sigreturn kills it with SIGKILL)
 * and runs publish, heartbeat, next, latest and stale in a loop, with
 * malloc, calloc, realloc and free wrapped to count calls. It reports the
 * counts through a pipe and leaves by the raw exit system call.
 */
#include <linux/seccomp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/alloc_count.h"
#include "tests/testutil.h"

struct verdict {
	unsigned long allocs;
	uint64_t received, lost, latest_ok, stale_seen;
};

static void child(const char *inst, int fd)
{
	struct bus_writer_opts o = { .capacity = 64, .gid = (gid_t)-1 };
	struct bus_writer *w = bus_writer_open(inst, "rt", TU_REC_TYPE, sizeof(struct tu_rec), &o);
	struct bus_reader *r =
		w ? bus_reader_open(inst, "rt", TU_REC_TYPE, sizeof(struct tu_rec), BUS_FROM_HEAD)
		  : NULL;
	if (!r)
		syscall(SYS_exit, 2);
	struct tu_rec rec, out;
	struct verdict v = { 0 };
	int64_t t = bus_now_ns();
	alloc_count_zero();
	alloc_counting = 1;
	if (prctl(PR_SET_SECCOMP, SECCOMP_MODE_STRICT) != 0)
		syscall(SYS_exit, 3);
	/* from here on any other system call is fatal */
	for (uint64_t i = 0; i < 100000; i++) {
		tu_rec_fill(&rec, i, t + (int64_t)i);
		bus_writer_publish(w, &rec, rec.h.t_ns);
		if (i % 3 == 0)
			bus_writer_heartbeat(w, t + (int64_t)i);
		uint64_t lost;
		/* read in alternate runs of 200 (> capacity 64): keeps up,
		 * then is lapped; the last run is drained below */
		if (i % 400 < 200 || i == 99999)
			while (bus_reader_next(r, &out, &lost) == 1) {
				v.received++;
				v.lost += lost;
			}
		v.latest_ok += (uint64_t)bus_reader_latest(r, &out);
		v.stale_seen += bus_reader_stale(r, t + (int64_t)i + 1000, 100);
		(void)bus_reader_heartbeat_ns(r);
	}
	alloc_counting = 0;
	v.allocs = (unsigned long)alloc_count_total();
	if (write(fd, &v, sizeof v) != (ssize_t)sizeof v)
		syscall(SYS_exit, 4);
	syscall(SYS_exit, 0);
}

static void test_rt_calls_make_no_syscall_and_no_allocation(void **state)
{
	(void)state;
	const char *inst = tu_instance("rt");
	tu_cleanup_channel(inst, "rt");
	int fds[2];
	assert_int_equal(pipe(fds), 0);
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0)
		child(inst, fds[1]);
	int st = tu_wait_child(pid, 60000);
	if (WIFSIGNALED(st))
		fail_msg("child killed by signal %d: a real-time bus call made a system call",
			 WTERMSIG(st));
	assert_true(WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 0);
	struct verdict v;
	tu_read_all(fds[0], &v, sizeof v);
	printf("in seccomp strict mode: %llu received, %llu lost, %llu latest reads, "
	       "%lu allocation calls\n",
	       (unsigned long long)v.received, (unsigned long long)v.lost,
	       (unsigned long long)v.latest_ok, v.allocs);
	assert_int_equal(v.allocs, 0);
	assert_int_equal(v.latest_ok, 100000);
	assert_int_equal(v.received + v.lost, 100000);
	assert_true(v.lost > 0);       /* the lapping path ran too */
	assert_int_equal(v.stale_seen, 100000);
}

static void test_seccomp_harness_catches_a_syscall(void **state)
{
	(void)state;
	/* The harness itself must be able to fail: a getpid() in strict mode
	 * has to kill the child. */
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		if (prctl(PR_SET_SECCOMP, SECCOMP_MODE_STRICT) != 0)
			syscall(SYS_exit, 3);
		syscall(SYS_getpid);
		syscall(SYS_exit, 0);
	}
	int st = tu_wait_child(pid, 10000);
	assert_true(WIFSIGNALED(st));
	assert_int_equal(WTERMSIG(st), SIGKILL);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rt_calls_make_no_syscall_and_no_allocation),
		cmocka_unit_test(test_seccomp_harness_catches_a_syscall),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
