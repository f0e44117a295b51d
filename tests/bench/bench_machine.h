/*
 * bench_machine.h - machine facts for the benchmark reports (see
 * bench_machine.c).
 */
#ifndef RTRIG_BENCH_MACHINE_H
#define RTRIG_BENCH_MACHINE_H

#include <stddef.h>

/* First line of path, without its newline, or "unknown (<reason>)". */
void bench_read_line(const char *path, char *out, size_t len);
/* CPU model name; *virt = 1 when the hypervisor flag is set. */
void bench_cpu_model(char *out, size_t len, int *virt);
/* Nanoseconds one clock_gettime(CLOCK_MONOTONIC) costs here. */
double bench_clock_cost_ns(void);

#endif
