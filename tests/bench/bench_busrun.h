/*
 * bench_busrun.h - the bus's runs of `make bench-bus` (bench_busrun.c): one
 * latency run (paced writer, one busy-polling reader) and one throughput
 * run (writer flat out, 1 to 3 readers), each its own processes.
 */
#ifndef RTRIG_BENCH_BUSRUN_H
#define RTRIG_BENCH_BUSRUN_H

#include <stddef.h>
#include <stdint.h>

#include "tests/bench/bench_stats.h"
#include "tests/bench/bench_util.h"

#define LAT_PERIOD_NS 2000LL  /* one record at least this far apart */
#define TP_RECORDS 3000000u   /* per throughput run */

extern char bench_instance[32]; /* "bench<pid>": every channel's instance */
extern int bench_problems;      /* records that did not check out, accounting errors */
extern const char *const bench_reader_role[BENCH_MAX_READERS]; /* "bus reader 1".. */

/* n one-way latencies into samples; summary in *out. 0, or nonzero on failure. */
int bench_bus_latency(struct bench_ctl *c, int64_t *samples, size_t n, struct bench_lat *out);
/* One throughput run with nreaders readers. 0, or nonzero on failure. */
int bench_bus_throughput(struct bench_ctl *c, int nreaders, struct bench_tp *out);

#endif
