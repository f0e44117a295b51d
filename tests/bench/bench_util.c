/*
 * bench_util.c - process plumbing of `make bench-bus`: shared mappings,
 * pinning and SCHED_FIFO, children that are always reaped, bounded waits
 * (see bench_util.h for the invariants).
 *
 * The parent keeps SIGCHLD, SIGINT, SIGTERM and SIGHUP blocked and takes them
 * with sigtimedwait() while it waits, so it sleeps without periodic wake-ups
 * (a waking process would preempt the pinned spinners) and still notices a
 * child's death, the run's deadline and a ^C at once.
 */
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "tests/bench/bench_util.h"

#define MAX_CHILDREN 8

struct child {
	pid_t pid;
	const char *role;
};

static struct child children[MAX_CHILDREN];
static int nchildren;
static sigset_t orig_mask;
static sigset_t wait_set;
static int interrupted;

void bench_child_fail(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fputs("bench_bus: ", stderr);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
	va_end(ap);
	_exit(1);
}

int bench_error(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fputs("bench_bus: ", stderr);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
	va_end(ap);
	return -1;
}

void *bench_shared_map(size_t len, const char *what)
{
	void *p = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS | MAP_POPULATE,
		       -1, 0);
	if (p == MAP_FAILED) {
		bench_error("cannot map %zu bytes of shared memory for the %s: %s (free some "
			    "memory)",
			    len, what, strerror(errno));
		return NULL;
	}
	return p;
}

void bench_shared_unmap(void *p, size_t len)
{
	if (p && munmap(p, len) < 0)
		bench_error("munmap of %zu bytes: %s (harmless: the process is ending)", len,
			    strerror(errno));
}

void bench_child_sched(int cpu, int want_fifo, struct bench_party *p, const char *role)
{
	cpu_set_t set;
	CPU_ZERO(&set);
	CPU_SET(cpu, &set);
	if (sched_setaffinity(0, sizeof set, &set) < 0)
		bench_child_fail("%s: cannot pin to CPU %d: %s (the benchmark needs CPUs 0 and 1 "
				 "online and allowed to it: check nproc and the cpuset)",
				 role, cpu, strerror(errno));
	p->policy = SCHED_OTHER;
	p->fifo_errno = 0;
	if (!want_fifo)
		return;
	struct sched_param sp = { .sched_priority = BENCH_RT_PRIO };
	if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0)
		p->policy = SCHED_FIFO;
	else
		p->fifo_errno = errno; /* fall back to SCHED_OTHER; the table says so */
}

int bench_signals_init(void)
{
	sigemptyset(&wait_set);
	sigaddset(&wait_set, SIGCHLD);
	sigaddset(&wait_set, SIGINT);
	sigaddset(&wait_set, SIGTERM);
	sigaddset(&wait_set, SIGHUP);
	if (sigprocmask(SIG_BLOCK, &wait_set, &orig_mask) < 0)
		return bench_error("sigprocmask: %s", strerror(errno));
	return 0;
}

int bench_interrupted(void)
{
	return interrupted;
}

/* Forgets child i (reaped). */
static void forget(int i)
{
	children[i] = children[--nchildren];
}

void bench_kill_all(void)
{
	while (nchildren > 0) {
		struct child *c = &children[nchildren - 1];
		if (kill(c->pid, SIGKILL) < 0 && errno != ESRCH)
			bench_error("cannot kill the %s (pid %ld): %s", c->role, (long)c->pid,
				    strerror(errno));
		while (waitpid(c->pid, NULL, 0) < 0) {
			if (errno != EINTR) {
				bench_error("cannot reap the %s (pid %ld): %s", c->role,
					    (long)c->pid, strerror(errno));
				break;
			}
		}
		forget(nchildren - 1);
	}
}

int bench_spawn(const char *role, int (*fn)(void *), void *arg)
{
	if (nchildren == MAX_CHILDREN) {
		bench_kill_all();
		return bench_error("too many children (%d) for the %s: raise MAX_CHILDREN",
				   MAX_CHILDREN, role);
	}
	fflush(NULL); /* or the child would inherit, and print, our buffers */
	pid_t parent = getpid();
	pid_t pid = fork();
	if (pid < 0) {
		int err = errno;
		bench_kill_all();
		return bench_error("cannot fork the %s: %s (process limit? check ulimit -u)", role,
				   strerror(err));
	}
	if (pid == 0) {
		if (prctl(PR_SET_PDEATHSIG, SIGKILL) < 0)
			bench_child_fail("%s: prctl(PR_SET_PDEATHSIG): %s", role, strerror(errno));
		if (getppid() != parent)
			_exit(1); /* the parent died before the prctl */
		if (sigprocmask(SIG_SETMASK, &orig_mask, NULL) < 0)
			bench_child_fail("%s: sigprocmask: %s", role, strerror(errno));
		_exit(fn(arg) == 0 ? 0 : 1);
	}
	children[nchildren].pid = pid;
	children[nchildren].role = role;
	nchildren++;
	return 0;
}

/* Reaps the children that have ended; -1 (after killing the rest) if one
 * failed. */
static int reap_ended(void)
{
	for (int i = 0; i < nchildren;) {
		int st;
		pid_t r = waitpid(children[i].pid, &st, WNOHANG);
		if (r == 0) {
			i++;
			continue;
		}
		if (r < 0) {
			if (errno == EINTR)
				continue;
			int err = errno;
			const char *role = children[i].role;
			forget(i);
			bench_kill_all();
			return bench_error("waitpid for the %s: %s", role, strerror(err));
		}
		const char *role = children[i].role;
		forget(i);
		if (WIFEXITED(st) && WEXITSTATUS(st) == 0)
			continue;
		if (WIFEXITED(st))
			bench_error("the %s (pid %ld) failed with exit status %d (its message is "
				    "above)",
				    role, (long)r, WEXITSTATUS(st));
		else
			bench_error("the %s (pid %ld) was killed by signal %d (%s)", role, (long)r,
				    WTERMSIG(st), strsignal(WTERMSIG(st)));
		bench_kill_all();
		return -1;
	}
	return 0;
}

int bench_wait_all(int64_t deadline_ns)
{
	for (;;) {
		if (reap_ended() < 0)
			return -1;
		if (nchildren == 0)
			return 0;
		int64_t left = deadline_ns - bus_now_ns();
		if (left <= 0) {
			for (int i = 0; i < nchildren; i++)
				bench_error("the %s (pid %ld) did not finish in time: killing it "
					    "(is another process hogging CPU 0 or 1?)",
					    children[i].role, (long)children[i].pid);
			bench_kill_all();
			return -1;
		}
		struct timespec ts = { .tv_sec = left / 1000000000, .tv_nsec = left % 1000000000 };
		int sig = sigtimedwait(&wait_set, NULL, &ts);
		if (sig < 0) {
			if (errno == EAGAIN || errno == EINTR)
				continue;
			int err = errno;
			bench_kill_all();
			return bench_error("sigtimedwait: %s", strerror(err));
		}
		if (sig != SIGCHLD) {
			interrupted = 1;
			bench_error("interrupted by %s: stopping the benchmark", strsignal(sig));
			bench_kill_all();
			return -2;
		}
	}
}

void bench_sleep_ns(int64_t ns)
{
	struct timespec t;
	if (clock_gettime(CLOCK_MONOTONIC, &t) < 0)
		bench_child_fail("clock_gettime(CLOCK_MONOTONIC): %s", strerror(errno));
	int64_t end = (int64_t)t.tv_sec * 1000000000 + t.tv_nsec + ns;
	t.tv_sec = end / 1000000000;
	t.tv_nsec = end % 1000000000;
	int rc;
	while ((rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL)) != 0) {
		if (rc != EINTR)
			bench_child_fail("clock_nanosleep: %s", strerror(rc));
	}
}

void bench_check_deadline(const struct bench_ctl *c, const char *role, const char *what)
{
	if (bus_now_ns() > c->deadline_ns)
		bench_child_fail("%s: timed out %s (the other side died or is starved of CPU)",
				 role, what);
}

void bench_wait_word(const struct bench_ctl *c, _Atomic uint32_t *word, uint32_t v,
		     const char *role, const char *what)
{
	/* acquire: pairs with the reader side's release store or increment of
	 * ready (bus readers, ck_ring consumer, floor answerer). */
	while (atomic_load_explicit(word, memory_order_acquire) < v) {
		bench_check_deadline(c, role, what);
		bench_sleep_ns(100000);
	}
}

static int tally_fifo_got, tally_fifo_refused, tally_refused_errno, tally_other;

int bench_run(struct bench_ctl *c, int64_t timeout_ns, const struct bench_role *roles, int n)
{
	bench_sleep_ns(BENCH_REST_NS);
	memset(c, 0, sizeof *c);
	c->deadline_ns = bus_now_ns() + timeout_ns;
	for (int i = 0; i < n; i++)
		if (bench_spawn(roles[i].name, roles[i].fn, roles[i].arg) < 0)
			return -1;
	/* A second of grace: a child that times out says why before the
	 * parent kills it. */
	int rc = bench_wait_all(c->deadline_ns + 1000000000LL);
	if (rc != 0)
		return rc;
	for (int i = 0; i < n; i++) {
		const struct bench_party *p = roles[i].party;
		if (!roles[i].fifo) {
			tally_other++;
		} else if (p->policy == SCHED_FIFO) {
			tally_fifo_got++;
		} else {
			tally_fifo_refused++;
			tally_refused_errno = p->fifo_errno;
		}
	}
	return 0;
}

void bench_sched_summary(int *fifo_got, int *fifo_refused, int *refused_errno, int *other)
{
	*fifo_got = tally_fifo_got;
	*fifo_refused = tally_fifo_refused;
	*refused_errno = tally_refused_errno;
	*other = tally_other;
}

void bench_tp_from_ctl(const struct bench_ctl *c, int nreaders, uint64_t n, struct bench_tp *out)
{
	*out = (struct bench_tp){ .nreaders = nreaders };
	const int64_t t0 = c->writer.t_start_ns;
	out->writer_ns = (double)(c->writer.t_end_ns - t0) / (double)n;
	for (int j = 0; j < nreaders; j++) {
		const struct bench_party *r = &c->reader[j];
		int64_t span = r->t_end_ns - t0;
		/* records per ns * 1e3 = millions per second */
		out->rx_mrec_s[j] = span > 0 ? (double)r->received * 1e3 / (double)span : 0.0;
		out->loss_pct[j] = 100.0 * (double)r->lost / (double)n;
		out->bad[j] = r->bad;
	}
}
