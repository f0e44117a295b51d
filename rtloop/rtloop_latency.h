/*
 * rtloop_latency.h - `rtloop --latency-test`: the daemon's runtime and
 * thread setup (rt_proc, rt_thread: SCHED_FIFO, affinity, locked memory,
 * cpu_dma_latency, absolute sleeps) running the real control cycle
 * (rtl_core_step: controller under WOB control, cmd and ctl published on a
 * private bus instance) on recorded inputs, then the latency summary in
 * cyclictest's terms: the histogram of wake-up latency in 1 us bins, min,
 * avg, max, overflows, and p50/p99/p99.9 with the compute time's p50/p99.
 *
 * Invariants: the input table, the controller and the bus segments exist
 * and are touched before the first cycle; the cycle indexes the table
 * (wrapping at its end) and never allocates; the private instance's
 * segments are removed at the end.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_LATENCY_H
#define RTRIG_RTLOOP_RTLOOP_LATENCY_H

#include "rtloop/rtloop_config.h"

struct rtl_latency_opts {
	double duration_s;       /* run this long */
	const char *inputs;      /* rigsim CSV; NULL: record the built-in table */
};

/* Returns the exit status (0, 1 on a failure, 2 when refusing degraded). */
int rtl_latency_run(struct rtl_config *cfg, const struct rtl_latency_opts *o);

#endif
