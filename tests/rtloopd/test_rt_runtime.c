/*
 * test_rt_runtime.c - the real-time runtime and the request mailbox on
 * their own (threads in one process; also run under ThreadSanitizer):
 *  - histograms: bins, overflow, quantiles by the cyclictest convention;
 *  - the seqlocked snapshot: a reader racing a writer only ever copies
 *    records that were written whole;
 *  - the mailbox: requests arrive in order, batches whole in one take,
 *    verdicts come back to the right slot;
 *  - the periodic thread: its period, its ticks, overruns skipped to the
 *    next future period without a catch-up burst, rt_thread_current();
 *  - with privilege: the thread runs SCHED_FIFO at the priority asked,
 *    pinned to the CPU asked, as the thread rt_thread_tid() names; the
 *    process holds /dev/cpu_dma_latency at 0 until released; a refusal
 *    despite privilege is explained as real-time group scheduling;
 *  - without privilege (a child as nobody): SCHED_FIFO refused with the
 *    reason, degraded or refused as asked;
 *  - the watchdog (rt_notify): WATCHDOG=1 only while the cycle count
 *    advances.
 */
#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include "rtloop/rt_hist.h"
#include "rtloop/rt_proc.h"
#include "rtloop/rt_snap.h"
#include "rtloop/rt_thread.h"
#include "rtloop/rtloop_mbox.h"
#include "rtloop/rt_notify.h"
#include "tests/testutil.h"

static void test_hist_bins_and_quantiles(void **state)
{
	(void)state;
	static struct rt_hist h;
	static struct rt_hist_snap s;
	rt_hist_init(&h, 1000);
	rt_hist_read(&h, &s);
	assert_int_equal(rt_hist_quantile_ns(&s, 0.5), -1);
	for (int us = 1; us <= 1000; us++)
		rt_hist_add(&h, us * 1000 + 500); /* one value in each bin 1..1000 */
	rt_hist_add(&h, -5);                      /* counts as 0 */
	rt_hist_add(&h, 50000000);                /* 50 ms: overflow */
	rt_hist_read(&h, &s);
	assert_int_equal(rt_hist_total(&s), 1002);
	assert_int_equal(s.overflow, 1);
	assert_int_equal(s.bins[0], 1);
	assert_int_equal(s.bins[1], 1);
	assert_int_equal(s.bins[1000], 1);
	assert_int_equal(s.min_ns, 0);
	assert_int_equal(s.max_ns, 50000000);
	/* rank ceil(q * 1002): 501 -> bin 500, 992 -> bin 991, 1001 -> bin 1000 */
	assert_int_equal(rt_hist_quantile_ns(&s, 0.5), 500000);
	assert_int_equal(rt_hist_quantile_ns(&s, 0.99), 991000);
	assert_int_equal(rt_hist_quantile_ns(&s, 0.999), 1000000);
	assert_int_equal(rt_hist_quantile_ns(&s, 1.0), 50000000); /* in the overflow: the max */
	static struct rt_hist_snap t;
	t = s;
	rt_hist_merge(&t, &s);
	assert_int_equal(rt_hist_total(&t), 2004);
	assert_int_equal(rt_hist_quantile_ns(&t, 0.5), 500000);
}

#define SNAP_WRITES 300000
struct snap_rec {
	uint64_t seq, a, b, c;
};
static struct rt_snap snap;
static _Atomic int writer_done;

static void *snap_writer(void *arg)
{
	(void)arg;
	for (uint64_t i = 1; i <= SNAP_WRITES; i++) {
		struct snap_rec r = { i, i * 3, i * 7, ~i };
		rt_snap_write(&snap, &r, sizeof r);
	}
	atomic_store(&writer_done, 1);
	return NULL;
}

static void test_snapshot_never_torn(void **state)
{
	(void)state;
	rt_snap_init(&snap);
	atomic_store(&writer_done, 0);
	pthread_t t;
	assert_int_equal(pthread_create(&t, NULL, snap_writer, NULL), 0);
	uint64_t reads = 0, last = 0, failed = 0;
	while (!atomic_load(&writer_done) || reads < 1000) {
		struct snap_rec r;
		if (!rt_snap_read(&snap, &r, sizeof r)) {
			failed++;
			continue;
		}
		reads++;
		if (r.seq == 0)
			continue;
		assert_true(r.a == r.seq * 3 && r.b == r.seq * 7 && r.c == ~r.seq);
		assert_true(r.seq >= last); /* never older than a copy already seen */
		last = r.seq;
	}
	pthread_join(t, NULL);
	print_message("%llu consistent copies, %llu gave up\n", (unsigned long long)reads,
		      (unsigned long long)failed);
	struct snap_rec r;
	assert_true(rt_snap_read(&snap, &r, sizeof r));
	assert_true(r.seq == SNAP_WRITES);
}

#define MBOX_BATCHES 20000
static struct rtl_mbox mbox;
static _Atomic int consumer_stop;
static uint64_t consumer_errors;

/* value encodes (batch << 8) | (index << 4) | size */
static void *mbox_consumer(void *arg)
{
	(void)arg;
	static struct ctl_request got[RTL_MBOX_SLOTS];
	uint32_t idx[RTL_MBOX_SLOTS];
	uint64_t next_batch = 0;
	while (!atomic_load(&consumer_stop)) {
		size_t n = rtl_mbox_take(&mbox, got, idx, RTL_MBOX_SLOTS);
		size_t i = 0;
		while (i < n) { /* whole batches, in order */
			uint64_t v = (uint64_t)got[i].value;
			uint64_t batch = v >> 8, size = v & 15;
			if (batch != next_batch || ((v >> 4) & 15) != 0 || i + size > n)
				consumer_errors++;
			for (size_t k = 0; k < size && i + k < n; k++)
				got[i + k].result = (enum ctl_refusal)((batch + k) % 3);
			i += size ? size : 1;
			next_batch = batch + 1;
		}
		rtl_mbox_finish(&mbox, got, idx, n);
	}
	return NULL;
}

static void test_mailbox_order_batches_verdicts(void **state)
{
	(void)state;
	rtl_mbox_init(&mbox);
	atomic_store(&consumer_stop, 0);
	consumer_errors = 0;
	pthread_t t;
	assert_int_equal(pthread_create(&t, NULL, mbox_consumer, NULL), 0);
	uint64_t full = 0;
	for (uint64_t b = 0; b < MBOX_BATCHES; b++) {
		size_t size = 1 + b % 5;
		struct ctl_request req[8];
		for (size_t k = 0; k < size; k++)
			req[k] = (struct ctl_request){ .kind = CTL_REQ_WOB,
						       .value = (double)((b << 8) | (k << 4) | size) };
		uint32_t idx[8];
		while (rtl_mbox_post(&mbox, req, NULL, size, idx) < 0)
			full++; /* ring full: the consumer catches up */
		for (size_t k = 0; k < size; k++) {
			struct ctl_request v;
			while (!rtl_mbox_collect(&mbox, idx[k], &v)) {
			}
			assert_true(v.value == req[k].value);
			assert_int_equal(v.result, (enum ctl_refusal)((b + k) % 3));
		}
	}
	atomic_store(&consumer_stop, 1);
	pthread_join(t, NULL);
	assert_int_equal(consumer_errors, 0);
}

/* periodic thread */
#define NT 400
static struct rt_tick ticks[NT];
static int64_t ends[NT];
static _Atomic int current_seen;

static void slow_cycle(void *arg, const struct rt_tick *t)
{
	(void)arg;
	if (t->cycle < NT)
		ticks[t->cycle] = *t;
	if (rt_thread_current())
		atomic_store_explicit(&current_seen, 1, memory_order_relaxed);
	if (t->cycle % 50 == 25) { /* 3.5 periods of work */
		int64_t until = t->wake_ns + 3500000;
		while (rt_now_ns() < until) {
		}
	}
	if (t->cycle < NT)
		ends[t->cycle] = rt_now_ns();
}

static void test_thread_period_and_overruns(void **state)
{
	(void)state;
	char err[RT_ERR_MAX];
	atomic_store(&current_seen, 0);
	struct rt_thread_opts o = { .name = "rt-test", .period_ns = 1000000, .priority = 50,
				    .cpu = -1, .stack_bytes = 256 * 1024, .max_cycles = NT,
				    .cycle = slow_cycle };
	struct rt_thread *t = rt_thread_start(&o, err);
	assert_non_null(t);
	assert_false(rt_thread_current()); /* not on this thread */
	while (!rt_thread_finished(t))
		usleep(1000);
	struct rt_status st;
	assert_true(rt_thread_status(t, &st));
	static struct rt_hist_snap lat;
	rt_thread_hists(t, &lat, NULL);
	rt_thread_join(t);
	assert_int_equal(st.cycles, NT);
	assert_int_equal(rt_hist_total(&lat), NT);
	assert_true(atomic_load(&current_seen));
	uint64_t skipped = 0;
	for (int i = 1; i < NT; i++) {
		int64_t gap = ticks[i].planned_ns - ticks[i - 1].planned_ns;
		assert_true(gap % 1000000 == 0 && gap >= 1000000); /* on the grid */
		assert_true(ticks[i].planned_ns > ends[i - 1]);    /* never already past: no burst */
		assert_true(ticks[i].latency_ns == ticks[i].wake_ns - ticks[i].planned_ns);
		assert_true(ticks[i].latency_ns >= 0);
		skipped += (uint64_t)(gap / 1000000 - 1);
		assert_int_equal(ticks[i].overruns, skipped);
	}
	/* 8 slow cycles of 3.5 periods each skip at least 3 periods */
	assert_true(skipped >= 8 * 3);
	assert_true(st.overruns >= skipped); /* plus any after the last tick */
	double span = (double)(ticks[NT - 1].planned_ns - ticks[0].planned_ns) * 1e-9;
	assert_true(span >= (NT - 1) * 1e-3);
	print_message("%d cycles, %llu periods skipped, max latency %.1f us\n", NT,
		      (unsigned long long)skipped, (double)lat.max_ns * 1e-3);
}

/* What the periodic thread sees of its own scheduling, on its first cycle. */
struct sched_seen {
	int policy, priority, ncpus, on_cpu;
	pid_t tid;
	int cycles;
};

static void sched_cycle(void *arg, const struct rt_tick *t)
{
	(void)t;
	struct sched_seen *s = arg;
	if (s->cycles++ > 0)
		return;
	struct sched_param sp;
	cpu_set_t set;
	s->policy = sched_getscheduler(0);
	s->priority = sched_getparam(0, &sp) == 0 ? sp.sched_priority : -1;
	s->ncpus = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : -1;
	s->on_cpu = -1;
	for (int c = 0; c < CPU_SETSIZE && s->ncpus == 1; c++)
		if (CPU_ISSET(c, &set))
			s->on_cpu = c;
	s->tid = gettid();
}

static void test_thread_scheduling_as_asked(void **state)
{
	(void)state;
	if (geteuid() != 0) {
		print_message("skipped: SCHED_FIFO needs root here\n");
		skip();
	}
	const int cpu = (int)sysconf(_SC_NPROCESSORS_ONLN) - 1;
	static struct sched_seen seen;
	struct rt_thread_opts o = { .name = "rt-sched", .period_ns = 1000000, .priority = 37,
				    .cpu = cpu, .refuse_degraded = true, .max_cycles = 5,
				    .cycle = sched_cycle, .arg = &seen };
	char err[RT_ERR_MAX];
	struct rt_thread *t = rt_thread_start(&o, err);
	if (!t)
		fail_msg("%s", err);
	while (!rt_thread_finished(t))
		usleep(1000);
	pid_t tid = rt_thread_tid(t);
	rt_thread_join(t);
	print_message("policy %d priority %d, %d CPU(s), on CPU %d (asked %d), tid %d\n",
		      seen.policy, seen.priority, seen.ncpus, seen.on_cpu, cpu, (int)seen.tid);
	assert_int_equal(seen.cycles, 5);
	assert_int_equal(seen.policy, SCHED_FIFO);
	assert_int_equal(seen.priority, 37);
	assert_int_equal(seen.ncpus, 1);
	assert_int_equal(seen.on_cpu, cpu);
	assert_int_equal(seen.tid, tid);
	/* a CPU the machine does not have: refused, named */
	o.cpu = CPU_SETSIZE - 1;
	assert_null(rt_thread_start(&o, err));
	assert_non_null(strstr(err, "CPU"));
	/* refused although privileged: the explanation is the group's */
	char why[RT_ERR_MAX];
	rt_explain_fifo(EPERM, 37, why);
	assert_non_null(strstr(why, "real-time group scheduling"));
	rt_explain_fifo(EINVAL, 37, why);
	assert_non_null(strstr(why, "SCHED_FIFO priority 37 refused"));
}

static void test_dma_latency_held(void **state)
{
	(void)state;
	static struct rt_proc p;
	rt_proc_setup(&p, 0);
	if (p.dma_absent) {
		print_message("skipped: no /dev/cpu_dma_latency on this machine\n");
		rt_proc_release(&p);
		skip();
	}
	if (geteuid() != 0) {
		/* the device is root's: not held, said why */
		assert_false(p.dma_held);
		assert_non_null(strstr(p.dma_why, "/dev/cpu_dma_latency"));
		rt_proc_release(&p);
		return;
	}
	assert_true(p.dma_held);
	assert_true(p.dma_fd >= 0);
	char link[64], target[128] = "";
	snprintf(link, sizeof link, "/proc/self/fd/%d", p.dma_fd);
	assert_true(readlink(link, target, sizeof target - 1) > 0);
	assert_string_equal(target, "/dev/cpu_dma_latency");
	/* the aggregated request reads 0 (microseconds) while ours holds */
	int fd = open("/dev/cpu_dma_latency", O_RDONLY | O_CLOEXEC);
	assert_true(fd >= 0);
	int32_t us = -1;
	assert_int_equal(read(fd, &us, sizeof us), (ssize_t)sizeof us);
	close(fd);
	assert_int_equal(us, 0);
	int held_fd = p.dma_fd;
	rt_proc_release(&p);
	assert_false(p.dma_held);
	assert_int_equal(p.dma_fd, -1);
	assert_int_equal(fcntl(held_fd, F_GETFD), -1); /* the request dropped */
}

static void count_cycle(void *arg, const struct rt_tick *t)
{
	(void)t;
	(*(int *)arg)++;
}

/* In a child as nobody: 0 = all as expected, else the failing step. */
static int unprivileged_child(void)
{
	if (setgroups(0, NULL) < 0 || setgid(65534) < 0 || setuid(65534) < 0)
		return 10;
	char why[RT_ERR_MAX];
	if (rt_probe_fifo(50, why) == 0 || !strstr(why, "no real-time privilege"))
		return 11;
	int n = 0;
	struct rt_thread_opts o = { .name = "rt-degr", .period_ns = 1000000, .priority = 50,
				    .cpu = -1, .refuse_degraded = true, .max_cycles = 20,
				    .cycle = count_cycle, .arg = &n };
	char err[RT_ERR_MAX];
	if (rt_thread_start(&o, err) || !strstr(err, "refusing to run degraded"))
		return 12;
	o.refuse_degraded = false;
	struct rt_thread *t = rt_thread_start(&o, err);
	const char *reason;
	if (!t || !rt_thread_degraded(t, &reason) || !strstr(reason, "RLIMIT_RTPRIO"))
		return 13;
	while (!rt_thread_finished(t))
		usleep(1000);
	rt_thread_join(t);
	return n == 20 ? 0 : 14;
}

static void test_unprivileged_thread_degrades(void **state)
{
	(void)state;
	if (geteuid() != 0) {
		print_message("skipped: needs root to drop to another uid\n");
		skip();
	}
	char why[RT_ERR_MAX];
	assert_int_equal(rt_probe_fifo(50, why), 0); /* root may */
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0)
		_exit(unprivileged_child());
	int st = tu_wait_child(pid, 10000);
	assert_true(WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 0);
}

static int watchdog_kicks(int fd)
{
	int n = 0;
	char msg[256];
	ssize_t r;
	while ((r = recv(fd, msg, sizeof msg - 1, MSG_DONTWAIT)) > 0) {
		msg[r] = '\0';
		n += strstr(msg, "WATCHDOG=1") != NULL;
	}
	return n;
}

static void test_watchdog_fed_only_on_progress(void **state)
{
	(void)state;
	char path[108];
	snprintf(path, sizeof path, "/tmp/rt-notify.%d", (int)getpid());
	unlink(path);
	int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	assert_true(fd >= 0);
	struct sockaddr_un a = { .sun_family = AF_UNIX };
	snprintf(a.sun_path, sizeof a.sun_path, "%s", path);
	assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof a), 0);
	setenv("NOTIFY_SOCKET", path, 1);
	setenv("WATCHDOG_USEC", "100000", 1); /* kicks due every 25 ms */
	struct rt_notify n;
	rt_notify_init(&n, "test"); /* sd_notify reads NOTIFY_SOCKET at each call: kept set */
	assert_int_equal(n.watchdog_ns, 100000000);
	const int64_t ms = 1000000;
	int64_t t0 = 1000 * ms;
	rt_notify_tick(&n, t0, 10);            /* progress: kick */
	rt_notify_tick(&n, t0 + 10 * ms, 20);  /* not due yet */
	assert_int_equal(watchdog_kicks(fd), 1);
	rt_notify_tick(&n, t0 + 30 * ms, 20);  /* due, progress: kick */
	rt_notify_tick(&n, t0 + 60 * ms, 20);  /* due, no progress: none */
	rt_notify_tick(&n, t0 + 90 * ms, 20);  /* still stalled: none */
	assert_int_equal(watchdog_kicks(fd), 1);
	assert_true(n.stalled_said);
	rt_notify_tick(&n, t0 + 120 * ms, 21); /* moving again: kick */
	assert_int_equal(watchdog_kicks(fd), 1);
	unsetenv("NOTIFY_SOCKET");
	unsetenv("WATCHDOG_USEC");
	close(fd);
	unlink(path);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_hist_bins_and_quantiles),
		cmocka_unit_test(test_snapshot_never_torn),
		cmocka_unit_test(test_mailbox_order_batches_verdicts),
		cmocka_unit_test(test_thread_period_and_overruns),
		cmocka_unit_test(test_thread_scheduling_as_asked),
		cmocka_unit_test(test_dma_latency_held),
		cmocka_unit_test(test_unprivileged_thread_degrades),
		cmocka_unit_test(test_watchdog_fed_only_on_progress),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
