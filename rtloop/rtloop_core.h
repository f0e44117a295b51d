/*
 * rtloop_core.h - the work of one control cycle once the inputs are known,
 * shared by the daemon (inputs from the bus) and the latency test (inputs
 * from a recorded table): take the operator requests handed over in the
 * mailbox, step the controller, give the verdicts back, publish `cmd` and
 * `ctl`.
 *
 * Invariants
 *  - rtl_core_step() runs on the control thread only; it makes no
 *    allocation, no blocking call, no formatting and no system call
 *    (bus_writer_publish and clock_gettime through the vDSO).
 *  - Every cycle publishes exactly one cmd and one ctl record, stamped with
 *    the cycle's time (h.t_ns = the wake-up).
 *  - Everything it touches is allocated and written before the first cycle.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_CORE_H
#define RTRIG_RTLOOP_RTLOOP_CORE_H

#include <stdint.h>

#include "rtloop/ctl_controller.h"
#include "rtloop/rt_thread.h"
#include "rtloop/rtloop_mbox.h"
#include "shm/bus.h"
#include "shm/channels.h"

struct rtl_core {
	struct ctl_controller *ctl;
	struct bus_writer *cmd_w;
	struct bus_writer *ctl_w;
	struct rtl_mbox *mbox;       /* NULL: no operator requests */
	uint32_t rt_flags;           /* CH_RT_MEMLOCK, CH_RT_DMA (CH_RT_FIFO from the tick) */
	/* per-cycle scratch, owned by the control thread */
	struct ctl_request req[RTL_MBOX_SLOTS];
	uint32_t req_idx[RTL_MBOX_SLOTS];
	struct ctl_outputs out;
	struct ch_cmd_rec cmd;
	struct ch_ctl_rec rec;
	int64_t latency_max_ns;
};

/* in: filled by the caller except requests. */
void rtl_core_step(struct rtl_core *c, const struct rt_tick *tick, struct ctl_inputs *in);

/* Fills a ctl record from one cycle's inputs and outputs (pure). */
void rtl_core_ctl_rec(struct ch_ctl_rec *r, uint64_t cycle, const struct ctl_inputs *in,
		      const struct ctl_outputs *out);

#endif
