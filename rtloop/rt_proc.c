/*
 * rt_proc.c - memory locking, allocator settings, cpu_dma_latency and the
 * diagnosis of refused real-time scheduling (see rt_proc.h).
 *
 * Invariant: every system call's result is checked and a failure becomes a
 * sentence in struct rt_proc (or why[]) with the cause and the fix.
 */
#include <errno.h>
#include <fcntl.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include "rtloop/rt_proc.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RT_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define RT_SANITIZER 1
#endif
#endif
#ifndef RT_SANITIZER
#define RT_SANITIZER 0
#endif

#define CAP_IPC_LOCK_BIT 14
#define CAP_SYS_NICE_BIT 23

static bool has_cap(int bit);

void rt_touch(void *p, size_t n)
{
	volatile unsigned char *b = p;
	long page = sysconf(_SC_PAGESIZE);
	size_t step = page > 0 ? (size_t)page : 4096;
	for (size_t i = 0; i < n; i += step)
		b[i] = 0;
	if (n)
		b[n - 1] = 0;
}

static void lock_memory(struct rt_proc *p)
{
	p->mem_locked = false;
	if (RT_SANITIZER) {
		snprintf(p->mem_why, RT_ERR_MAX,
			 "memory not locked: this is a sanitizer build (its shadow memory cannot "
			 "be locked); use the normal build for real-time runs");
		return;
	}
	struct rlimit rl = { 0, 0 };
	if (getrlimit(RLIMIT_MEMLOCK, &rl) < 0)
		rl.rlim_cur = 0;
	/* With a finite limit and no CAP_IPC_LOCK, MCL_FUTURE would make every
	 * later allocation beyond the limit fail: do not lock at all then. */
	if (!has_cap(CAP_IPC_LOCK_BIT) && rl.rlim_cur != RLIM_INFINITY) {
		snprintf(p->mem_why, RT_ERR_MAX,
			 "memory not locked: no CAP_IPC_LOCK and RLIMIT_MEMLOCK is %llu KiB (locking "
			 "all present and future memory needs it unlimited): page faults may delay "
			 "the cycle; run as root, grant CAP_IPC_LOCK, or set LimitMEMLOCK=infinity "
			 "in the unit",
			 (unsigned long long)rl.rlim_cur / 1024);
		return;
	}
	if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
		p->mem_locked = true;
		p->mem_why[0] = '\0';
		return;
	}
	snprintf(p->mem_why, RT_ERR_MAX,
		 "memory not locked: mlockall: %s: page faults may delay the cycle; run as root, "
		 "grant CAP_IPC_LOCK, or set LimitMEMLOCK=infinity in the unit",
		 strerror(errno));
}

static void hold_dma_latency(struct rt_proc *p)
{
	p->dma_fd = -1;
	p->dma_held = p->dma_absent = false;
	p->dma_why[0] = '\0';
	int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
	if (fd < 0) {
		if (errno == ENOENT) {
			p->dma_absent = true;
			return;
		}
		snprintf(p->dma_why, RT_ERR_MAX,
			 "/dev/cpu_dma_latency: open: %s: deep CPU idle states stay allowed (wake-up "
			 "latency may grow); run as root or give the service write access to it",
			 strerror(errno));
		return;
	}
	int32_t zero = 0;
	ssize_t w = write(fd, &zero, sizeof zero);
	if (w != (ssize_t)sizeof zero) {
		snprintf(p->dma_why, RT_ERR_MAX, "/dev/cpu_dma_latency: write: %s",
			 w < 0 ? strerror(errno) : "short write");
		close(fd);
		return;
	}
	p->dma_fd = fd; /* the request holds while the descriptor is open */
	p->dma_held = true;
}

void rt_proc_setup(struct rt_proc *p, size_t heap_reserve_bytes)
{
	/* The heap never shrinks and never hands out mmap'd chunks (each would
	 * be a fresh mapping to fault in); one arena for every thread. mallopt
	 * returns 1 on success; a refusal only costs residency, not
	 * correctness, so it is not reported. */
	(void)mallopt(M_TRIM_THRESHOLD, -1);
	(void)mallopt(M_MMAP_MAX, 0);
	(void)mallopt(M_ARENA_MAX, 1);
	lock_memory(p);
	if (heap_reserve_bytes) {
		void *m = malloc(heap_reserve_bytes);
		if (m) {
			rt_touch(m, heap_reserve_bytes);
			free(m); /* stays in the heap: no trimming */
		}
	}
	hold_dma_latency(p);
}

void rt_proc_release(struct rt_proc *p)
{
	if (p->dma_fd >= 0) {
		close(p->dma_fd);
		p->dma_fd = -1;
		p->dma_held = false;
	}
}

/* CapEff of this process has capability bit `bit`. */
static bool has_cap(int bit)
{
	FILE *f = fopen("/proc/self/status", "r");
	if (!f)
		return geteuid() == 0;
	char line[256];
	bool yes = false;
	while (fgets(line, sizeof line, f)) {
		unsigned long long cap;
		if (sscanf(line, "CapEff: %llx", &cap) == 1) {
			yes = (cap >> bit) & 1;
			break;
		}
	}
	fclose(f);
	return yes;
}

static long read_long_file(const char *path, long dflt)
{
	FILE *f = fopen(path, "r");
	long v = dflt;
	if (f) {
		if (fscanf(f, "%ld", &v) != 1)
			v = dflt;
		fclose(f);
	}
	return v;
}

void rt_explain_fifo(int err, int priority, char why[RT_ERR_MAX])
{
	if (err != EPERM) {
		snprintf(why, RT_ERR_MAX, "SCHED_FIFO priority %d refused: %s", priority,
			 strerror(err));
		return;
	}
	struct rlimit rl = { 0, 0 };
	if (getrlimit(RLIMIT_RTPRIO, &rl) < 0)
		rl.rlim_cur = 0;
	long runtime = read_long_file("/proc/sys/kernel/sched_rt_runtime_us", -1);
	if (runtime == 0) {
		snprintf(why, RT_ERR_MAX,
			 "SCHED_FIFO priority %d refused: kernel.sched_rt_runtime_us is 0 (no CPU "
			 "time for real-time tasks at all): set it to 950000 (sysctl)",
			 priority);
	} else if (has_cap(CAP_SYS_NICE_BIT) || rl.rlim_cur == RLIM_INFINITY ||
		   rl.rlim_cur >= (rlim_t)priority) {
		snprintf(why, RT_ERR_MAX,
			 "SCHED_FIFO priority %d refused although the process is privileged: "
			 "real-time group scheduling (CONFIG_RT_GROUP_SCHED) gives this cgroup no "
			 "real-time runtime (cpu.rt_runtime_us = 0); give the service's cgroup "
			 "real-time runtime or run it outside such a cgroup",
			 priority);
	} else {
		snprintf(why, RT_ERR_MAX,
			 "SCHED_FIFO priority %d refused: no real-time privilege (not root, no "
			 "CAP_SYS_NICE, RLIMIT_RTPRIO %llu); run as root, grant CAP_SYS_NICE "
			 "(AmbientCapabilities=CAP_SYS_NICE), or raise the limit (LimitRTPRIO=%d "
			 "in the unit, rtprio in /etc/security/limits.conf)",
			 priority, (unsigned long long)rl.rlim_cur, priority);
	}
}

static void *probe_main(void *arg)
{
	return arg;
}

int rt_probe_fifo(int priority, char why[RT_ERR_MAX])
{
	pthread_attr_t a;
	int rc = pthread_attr_init(&a);
	if (rc) {
		snprintf(why, RT_ERR_MAX, "pthread_attr_init: %s", strerror(rc));
		return -1;
	}
	struct sched_param sp = { .sched_priority = priority };
	rc = pthread_attr_setinheritsched(&a, PTHREAD_EXPLICIT_SCHED);
	if (!rc)
		rc = pthread_attr_setschedpolicy(&a, SCHED_FIFO);
	if (!rc)
		rc = pthread_attr_setschedparam(&a, &sp);
	if (!rc)
		rc = pthread_attr_setstacksize(&a, 64 * 1024);
	if (rc) {
		pthread_attr_destroy(&a);
		snprintf(why, RT_ERR_MAX, "SCHED_FIFO priority %d: thread attributes: %s", priority,
			 strerror(rc));
		return -1;
	}
	pthread_t t;
	rc = pthread_create(&t, &a, probe_main, NULL);
	pthread_attr_destroy(&a);
	if (rc) {
		rt_explain_fifo(rc, priority, why);
		return -1;
	}
	rc = pthread_join(t, NULL);
	if (rc) {
		snprintf(why, RT_ERR_MAX, "pthread_join of the SCHED_FIFO probe: %s", strerror(rc));
		return -1;
	}
	why[0] = '\0';
	return 0;
}

int rt_proc_verdict(const struct rt_proc *p, const char *prog, const char *refuse_key,
		    bool refuse, bool dma)
{
	if (!p->mem_locked) {
		if (refuse) {
			fprintf(stderr, "%s: refusing to run degraded (%s): %s\n", prog, refuse_key,
				p->mem_why);
			return 2;
		}
		fprintf(stderr, "%s: WARNING: %s (set %s = true to refuse instead)\n", prog,
			p->mem_why, refuse_key);
	}
	if (dma && p->dma_why[0])
		fprintf(stderr, "%s: WARNING: %s\n", prog, p->dma_why);
	return 0;
}
