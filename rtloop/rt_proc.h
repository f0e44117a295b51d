/*
 * rt_proc.h - the process-wide half of the real-time runtime: memory locked
 * and preallocated, /dev/cpu_dma_latency held at 0, and the diagnosis of why
 * real-time scheduling is refused. The thread half is rt_thread.h.
 *
 * Call order for a real-time program:
 *   rt_proc_setup()      mallopt (no trimming, no mmap'd chunks, one arena),
 *                        mlockall(MCL_CURRENT | MCL_FUTURE), a heap reserve
 *                        touched and returned to malloc, cpu_dma_latency 0
 *   ... allocate everything the cycle needs, touch it ...
 *   rt_thread_start()    the periodic thread
 *   ...
 *   rt_proc_release()    drops the cpu_dma_latency request
 *
 * Invariants
 *  - rt_proc_setup() prints nothing: every outcome is reported in struct
 *    rt_proc as a flag and a sentence naming the cause and the fix;
 *    rt_proc_verdict() prints them once, the same way for every daemon.
 *  - In sanitizer builds (ASan, TSan) memory is not locked: their shadow
 *    mappings are terabytes; the reason says so.
 */
#ifndef RTRIG_RTLOOP_RT_PROC_H
#define RTRIG_RTLOOP_RT_PROC_H

#include <stdbool.h>
#include <stddef.h>

#define RT_ERR_MAX 512

struct rt_proc {
	bool mem_locked;          /* mlockall succeeded */
	char mem_why[RT_ERR_MAX]; /* why not, and the fix ("" when locked) */
	bool dma_held;            /* /dev/cpu_dma_latency held at 0 */
	bool dma_absent;          /* the device does not exist (not an error) */
	char dma_why[RT_ERR_MAX]; /* why not held ("" when held or absent) */
	int dma_fd;               /* -1 when not held */
};

/* Locks memory and prepares the allocator; heap_reserve_bytes of heap are
 * touched once so that later allocations of the non-real-time threads come
 * from resident memory. Never fails: outcomes are in *p. */
void rt_proc_setup(struct rt_proc *p, size_t heap_reserve_bytes);

/*
 * Prints the outcome of rt_proc_setup() once, as "prog: WARNING: ..." lines
 * (memory not locked; cpu_dma_latency not held when dma matters), and
 * returns 2 when memory is not locked and refuse is set (the message then
 * names the key, e.g. "stepperd.refuse_degraded"), else 0.
 */
int rt_proc_verdict(const struct rt_proc *p, const char *prog, const char *refuse_key,
		    bool refuse, bool dma);

/* Drops the cpu_dma_latency request (closes the descriptor). */
void rt_proc_release(struct rt_proc *p);

/*
 * Checks whether this process may run a SCHED_FIFO thread at `priority` by
 * creating one that exits at once. 0 when it may; -1 with why set (the
 * cause — no privilege, RLIMIT_RTPRIO, real-time group scheduling — and
 * the fix) when not, or on another error.
 */
int rt_probe_fifo(int priority, char why[RT_ERR_MAX]);

/* The sentence for a refused SCHED_FIFO request (err = the errno). */
void rt_explain_fifo(int err, int priority, char why[RT_ERR_MAX]);

/* Writes to every page of [p, p + n) (prefaulting). */
void rt_touch(void *p, size_t n);

#endif
