/*
 * rtloop_report.h - the read-only answers of the control socket, formatted
 * on the non-real-time side: `get` (live parameters), `status` (one line of
 * key=value from the latest ctl record and the runtime), `latency` (the
 * histogram summary), `help`.
 *
 * Invariants: reads only lock-free sources (the ctl channel through a bus
 * reader, the runtime's seqlocked status and histograms, the parameter
 * mirror); never touches the control thread's state; output always fits the
 * buffer (truncated lines end in "...").
 */
#ifndef RTRIG_RTLOOP_RTLOOP_REPORT_H
#define RTRIG_RTLOOP_RTLOOP_REPORT_H

#include <stdbool.h>
#include <stddef.h>

#include "rtloop/ctl_params.h"
#include "rtloop/rt_thread.h"
#include "shm/bus.h"

/* "ok section.key=value ..." for every live key, or key alone; "error ..." */
void rtl_report_get(const struct ctl_params *p, const char *key, char *out, size_t n);

/* "ok cycle=... mode=... ..." */
void rtl_report_status(struct bus_reader *ctl_r, struct rt_thread *rt, char *out, size_t n);

/* "ok cycles=... min_us=... ..." (bins: the non-empty bins "us:count,...") */
void rtl_report_latency(struct rt_thread *rt, bool bins, char *out, size_t n);

void rtl_report_help(char *out, size_t n);

/* Value of one schema key in target, as text (doubles shortest exact). */
void rtl_fmt_key(const struct cfg_key *k, const void *target, char *buf, size_t n);

/* Shortest text that reads back as the same double. */
void rtl_fmt_double(char *buf, size_t n, double v);

#endif
