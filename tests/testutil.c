/*
 * testutil.c - see testutil.h.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "tests/testutil.h"

static uint64_t mix(uint64_t x)
{
	x ^= x >> 33;
	x *= 0xff51afd7ed558ccdull;
	x ^= x >> 33;
	x *= 0xc4ceb9fe1a85ec53ull;
	x ^= x >> 33;
	return x;
}

static uint64_t rec_sum(const struct tu_rec *r)
{
	uint64_t s = mix((uint64_t)r->h.t_ns) ^ mix(r->value + 1);
	for (int i = 0; i < 3; i++)
		s = mix(s ^ r->payload[i]);
	return s;
}

void tu_rec_fill(struct tu_rec *r, uint64_t value, int64_t t_ns)
{
	memset(r, 0, sizeof *r);
	r->h.t_ns = t_ns;
	r->value = value;
	for (int i = 0; i < 3; i++)
		r->payload[i] = mix(value * 3 + (uint64_t)i);
	r->sum = rec_sum(r);
}

int tu_rec_valid(const struct tu_rec *r)
{
	for (int i = 0; i < 3; i++)
		if (r->payload[i] != mix(r->value * 3 + (uint64_t)i))
			return 0;
	return r->sum == rec_sum(r);
}

#define MAX_CLEANUP 64
static struct {
	char instance[32];
	char channel[32];
} cleanup[MAX_CLEANUP];
static int ncleanup;
static pid_t cleanup_owner;

static void do_cleanup(void)
{
	if (getpid() != cleanup_owner)
		return; /* children leave the channels to the test process */
	for (int i = 0; i < ncleanup; i++)
		bus_unlink(cleanup[i].instance, cleanup[i].channel);
}

void tu_cleanup_channel(const char *instance, const char *channel)
{
	for (int i = 0; i < ncleanup; i++)
		if (!strcmp(cleanup[i].instance, instance) && !strcmp(cleanup[i].channel, channel))
			return;
	if (ncleanup == MAX_CLEANUP)
		return;
	if (ncleanup == 0) {
		cleanup_owner = getpid();
		atexit(do_cleanup);
	}
	snprintf(cleanup[ncleanup].instance, sizeof cleanup[0].instance, "%s", instance);
	snprintf(cleanup[ncleanup].channel, sizeof cleanup[0].channel, "%s", channel);
	ncleanup++;
}

const char *tu_instance(const char *tag)
{
	static char buf[8][32];
	static int next;
	char *b = buf[next++ % 8];
	snprintf(b, sizeof buf[0], "t%dx%s", (int)getpid(), tag);
	return b;
}

void tu_filter_from_env(void)
{
	const char *f = getenv("TEST_FILTER");
	if (f && *f)
		cmocka_set_test_filter(f);
}

int64_t tu_mono_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

void tu_sleep_ms(long ms)
{
	struct timespec ts = { .tv_sec = ms / 1000, .tv_nsec = (ms % 1000) * 1000000L };
	while (nanosleep(&ts, &ts) < 0 && errno == EINTR) {
	}
}

int tu_wait_child(pid_t pid, int timeout_ms)
{
	for (int waited = 0;; waited++) {
		int status;
		pid_t rc = waitpid(pid, &status, WNOHANG);
		if (rc == pid)
			return status;
		if (rc < 0) {
			fprintf(stderr, "tu_wait_child: waitpid(%d): %s\n", (int)pid, strerror(errno));
			return -1;
		}
		if (waited >= timeout_ms) {
			fprintf(stderr, "tu_wait_child: pid %d still running after %d ms: killed\n",
				(int)pid, timeout_ms);
			kill(pid, SIGKILL);
			waitpid(pid, &status, 0);
			return -1;
		}
		tu_sleep_ms(1);
	}
}

char *tu_run(const char *cmd, int *status)
{
	FILE *p = popen(cmd, "r");
	if (!p) {
		fprintf(stderr, "tu_run: %s: %s\n", cmd, strerror(errno));
		abort();
	}
	size_t cap = 1 << 16, n = 0, got;
	char *out = malloc(cap);
	if (!out)
		abort();
	while ((got = fread(out + n, 1, cap - 1 - n, p)) > 0) {
		n += got;
		if (n + 1 == cap) {
			cap *= 2;
			char *bigger = realloc(out, cap);
			if (!bigger)
				abort();
			out = bigger;
		}
	}
	out[n] = '\0';
	int st = pclose(p);
	*status = st != -1 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
	return out;
}

void tu_print_text(FILE *to, const char *text)
{
	fflush(stdout);
	fputs(text, to);
	if (*text && text[strlen(text) - 1] != '\n')
		fputc('\n', to);
	fflush(to);
}

bool tu_have_commands(const char *names)
{
	char cmd[512];
	snprintf(cmd, sizeof cmd, "for c in %s; do command -v \"$c\" || exit 1; done", names);
	int st;
	free(tu_run(cmd, &st));
	return st == 0;
}

const char *tu_no_memlock_prefix(void)
{
	if (!tu_have_commands("setpriv prlimit")) {
		print_message("skipped: util-linux's setpriv and prlimit are needed to take the "
			      "privilege to lock memory away\n");
		return NULL;
	}
	return "setpriv --bounding-set -ipc_lock prlimit --memlock=65536";
}

void tu_check_refuses_degraded(const char *wrap, const char *prog, const char *bin,
			       const char *sets)
{
	char cmd[1024], want[160];
	snprintf(cmd, sizeof cmd,
		 "%s timeout -s KILL 10 %s -c config/sim.ini %s --set %s.refuse_degraded=true 2>&1",
		 wrap, bin, sets, prog);
	int st;
	char *out = tu_run(cmd, &st);
	snprintf(want, sizeof want,
		 "%s: refusing to run degraded (%s.refuse_degraded): memory not locked", prog, prog);
	if (st != 2 || !strstr(out, want))
		fail_msg("%s: status %d, output:\n%s", cmd, st, out);
	free(out);
}

void tu_check_runs_degraded(const char *wrap, const char *prog, const char *bin,
			    const char *sets, const char *sig, const char *reason)
{
	char cmd[1024], warn[96], stop[96];
	snprintf(cmd, sizeof cmd,
		 "%s timeout --preserve-status -s %s 1 %s -c config/sim.ini %s 2>&1", wrap, sig, bin,
		 sets);
	int st;
	char *out = tu_run(cmd, &st);
	snprintf(warn, sizeof warn, "%s: WARNING: memory not locked", prog);
	snprintf(stop, sizeof stop, "stopping (%s)", reason);
	if (st != 0 || !strstr(out, warn) || !strstr(out, "I/O loop running") || !strstr(out, stop))
		fail_msg("%s: status %d, output:\n%s", cmd, st, out);
	free(out);
}

void tu_write_all(int fd, const void *buf, size_t n)
{
	const char *p = buf;
	while (n) {
		ssize_t w = write(fd, p, n);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0) {
			fprintf(stderr, "tu_write_all: %s\n", strerror(errno));
			abort();
		}
		p += w;
		n -= (size_t)w;
	}
}

void tu_read_all(int fd, void *buf, size_t n)
{
	char *p = buf;
	while (n) {
		ssize_t r = read(fd, p, n);
		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0) {
			fprintf(stderr, "tu_read_all: %s\n", r == 0 ? "end of file" : strerror(errno));
			abort();
		}
		p += r;
		n -= (size_t)r;
	}
}

void tu_die_with_parent(pid_t parent)
{
	if (prctl(PR_SET_PDEATHSIG, SIGKILL) < 0 || getppid() != parent)
		_exit(127);
}

const char *tu_file_text(const char *path)
{
	static char buf[1 << 17];
	buf[0] = '\0';
	FILE *f = fopen(path, "r");
	if (!f)
		return buf;
	size_t n = fread(buf, 1, sizeof buf - 1, f);
	buf[n] = '\0';
	fclose(f);
	return buf;
}

bool tu_file_has(const char *path, const char *who, const char *what, int timeout_ms)
{
	for (int t = 0; t <= timeout_ms; t += 5) {
		if (strstr(tu_file_text(path), what))
			return true;
		tu_sleep_ms(5);
	}
	fprintf(stderr, "%s's log lacks \"%s\":\n%s", who, what, tu_file_text(path));
	return false;
}
