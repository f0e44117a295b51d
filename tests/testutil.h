/*
 * testutil.h - helpers shared by rtrig's cmocka tests: unique bus instances
 * (so tests run side by side), a checksummed test record, child processes
 * with deadlines, and the TEST_FILTER environment variable.
 */
#ifndef RTRIG_TESTS_TESTUTIL_H
#define RTRIG_TESTS_TESTUTIL_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <setjmp.h> /* cmocka needs these three first */
#include <sys/types.h>
#include <cmocka.h>

#include "shm/bus.h"
#include "shm/bus_types.h"

#define TU_REC_TYPE BUS_TYPE_TEST

/* 64 bytes: head (24) + 4 payload words + checksum. */
struct tu_rec {
	struct bus_rec_head h;
	uint64_t value;
	uint64_t payload[3];
	uint64_t sum;
};

/* Fills value and payload from `value`; the checksum covers them and t_ns. */
void tu_rec_fill(struct tu_rec *r, uint64_t value, int64_t t_ns);
/* True when the checksum matches and the payload derives from value. */
int tu_rec_valid(const struct tu_rec *r);

/* "t<pid>x<tag>": an instance of our own; removes its channels at exit. */
const char *tu_instance(const char *tag);
/* Remember a channel of the instance for removal at exit. */
void tu_cleanup_channel(const char *instance, const char *channel);

/* Applies TEST_FILTER (a cmocka glob) if set. */
void tu_filter_from_env(void);

/* Waits for pid up to timeout_ms; kills it (SIGKILL) when late. Returns the
 * wait status, or -1 on timeout (after the kill). */
int tu_wait_child(pid_t pid, int timeout_ms);

/* In a forked child that will exec a daemon: the child gets SIGKILL when
 * the test process dies, even killed by a signal (no atexit runs then), so
 * no daemon outlives its test. Exits 127 if the parent is already gone. */
void tu_die_with_parent(pid_t parent);

/* How tu_spawn() starts a program (all zero: output to a pipe, the
 * environment as it is). */
struct tu_spawn_opts {
	const char *log_path;      /* output to this file (created, truncated), not a pipe */
	const char *notify_socket; /* NOTIFY_SOCKET, WATCHDOG_USEC=200000 and WATCHDOG_PID
				      set as systemd would (implies clean_notify) */
	uid_t uid;                 /* with as_uid: become uid:gid, no supplementary */
	gid_t gid;                 /* groups (needs root) */
	bool as_uid;
	bool stderr_only;          /* only stderr goes there; stdout stays the test's */
	bool nonblock;             /* the pipe's read end non-blocking */
	bool clean_notify;         /* the child without NOTIFY_SOCKET and WATCHDOG_* */
	char pad_[4];
};

/* Forks and execs argv[0] (argv NULL-terminated) as o says (o may be NULL);
 * returns its pid and, when its output goes to a pipe, the read end in
 * *out_fd (closed when out_fd is NULL). The child dies with the caller;
 * when it cannot set up or exec it says why on its output and exits 127.
 * Fails the test when it cannot fork. (tu_spawn.c) */
pid_t tu_spawn(const char *const *argv, const struct tu_spawn_opts *o, int *out_fd);

/* A file's text (a daemon's log) in a static buffer of 128 KiB, "" when it
 * cannot be read. */
const char *tu_file_text(const char *path);

/* Waits up to timeout_ms for what to appear in the file; on a timeout says
 * so on stderr with the file's text (labelled who) and returns false. */
bool tu_file_has(const char *path, const char *who, const char *what, int timeout_ms);

/* CLOCK_MONOTONIC in ns (for tests that do not link the bus's bus_now_ns). */
int64_t tu_mono_ns(void);

/* Sleeps for ms milliseconds (restarting on signals). */
void tu_sleep_ms(long ms);

/* Runs a shell command; returns what it wrote on stdout (malloc'd, NUL
 * terminated; the caller frees it) and its exit status in *status (-1 when
 * it did not exit normally). Asserts when it cannot be run. */
char *tu_run(const char *cmd, int *status);

/* Prints a program's output whole, on stdout or stderr: cmocka's
 * print_message and print_error cut what they print at their 1 KiB buffer. */
void tu_print_text(FILE *to, const char *text);

/* True when every program named (blank-separated) is on PATH. */
bool tu_have_commands(const char *names);

/* A shell prefix that runs a command without the privilege to lock memory
 * (CAP_IPC_LOCK dropped from the bounding set, RLIMIT_MEMLOCK 64 KiB), for
 * the degraded-mode tests; NULL, after saying so, when util-linux's setpriv
 * or prlimit is missing (the caller skips). */
const char *tu_no_memlock_prefix(void);

/* A daemon `prog` (binary bin, `sets` its --set arguments) run through the
 * prefix above: with PROG.refuse_degraded=true it exits 2 saying so (the
 * caller then checks that nothing was created); without, it warns that
 * memory is not locked, runs its I/O loop and stops with status 0 on
 * signal `sig` ("INT", "TERM") after 1 s, saying "stopping (reason)". */
void tu_check_refuses_degraded(const char *wrap, const char *prog, const char *bin,
			       const char *sets);
void tu_check_runs_degraded(const char *wrap, const char *prog, const char *bin,
			    const char *sets, const char *sig, const char *reason);

/* Writes / reads exactly n bytes on a pipe; asserts on failure. */
void tu_write_all(int fd, const void *buf, size_t n);
void tu_read_all(int fd, void *buf, size_t n);

#endif
