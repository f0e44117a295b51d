/*
 * rtloop_super.h - the non-real-time watch over the control cycle: writer
 * death of the device channels (the lock query, one system call each, done
 * here and handed to the cycle as a bit mask), and the log lines the cycle
 * itself may not write: trips with their cause, channels changing
 * freshness, overruns (rate-limited), segments replaced under us.
 *
 * Invariants
 *  - Uses its own reader handles (never the control thread's).
 *  - The dead mask is stored relaxed: a single word carrying nothing else
 *    (see rtloop_chan.h).
 *  - Each condition is logged on change, never every turn.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_SUPER_H
#define RTRIG_RTLOOP_RTLOOP_SUPER_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "rtloop/ctl_types.h"
#include "rtloop/rt_thread.h"
#include "shm/bus.h"

struct rtl_super {
	struct bus_reader *r[CTL_CHAN_COUNT]; /* ours, for lock queries */
	_Atomic uint32_t *dead_out;           /* the cycle's dead mask */
	int64_t period_ns, next_ns;
	uint32_t dead;
	bool said_err[CTL_CHAN_COUNT];
	bool said_replaced[CTL_CHAN_COUNT];
	bool have_ctl;
	uint32_t trips_seen, fresh_seen;
	uint64_t overruns_seen;
	int64_t next_overrun_log_ns;
};

void rtl_super_init(struct rtl_super *s, struct bus_reader *const r[CTL_CHAN_COUNT],
		    _Atomic uint32_t *dead_out, double period_s);

/* One turn: lock queries when due (first one at once), then the logs from
 * the latest ctl record and the runtime status. */
void rtl_super_tick(struct rtl_super *s, int64_t now_ns, struct bus_reader *ctl_r,
		    struct rt_thread *rt);

#endif
