/*
 * rtloop_mbox.h - the hand-over of operator requests from the non-real-time
 * thread (the control socket) to the control cycle, and of the verdicts
 * back: a single-producer, single-consumer ring of slots, each holding a
 * struct ctl_request and, for parameter changes, its own struct ctl_params
 * copy, so nothing is allocated or locked on either side.
 *
 * Slot states and who moves them:
 *   FREE   --producer: request written, then state (release [P1])--> POSTED
 *   POSTED --consumer: state (acquire [C1]) read, request read, stepped,
 *            verdict written, then state (release [C2])--> DONE
 *   DONE   --producer: state (acquire [P2]) read, verdict read--> FREE
 * [P1] pairs with [C1]: the consumer sees the whole request it takes.
 * [C2] pairs with [P2]: the producer sees the whole verdict.
 * FREE is stored relaxed: only the producer reads it, and the consumer
 * never touches a slot again after DONE.
 *
 * Invariants
 *  - The producer posts slots in ring order at its head, the consumer takes
 *    them in ring order at its tail, so requests are applied in the order
 *    posted. Each side keeps its own index (no shared index).
 *  - A batch (several requests of one socket line) is posted with its
 *    first slot's state stored last: the consumer, which stops at the first
 *    slot not POSTED, takes the whole batch in one cycle or none of it.
 *  - The consumer takes at most RTL_MBOX_SLOTS per cycle (every batch fits).
 *  - Consumer calls make no system call and no allocation.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_MBOX_H
#define RTRIG_RTLOOP_RTLOOP_MBOX_H

#include <stdalign.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rtloop/ctl_params.h"
#include "rtloop/ctl_types.h"

#define RTL_MBOX_SLOTS 32u /* a power of two */

enum rtl_slot_state { RTL_SLOT_FREE, RTL_SLOT_POSTED, RTL_SLOT_DONE };

struct rtl_slot {
	_Atomic uint32_t state;
	struct ctl_request req;    /* in: kind, mode, value; out: result, reason, cause */
	struct ctl_params params;  /* CTL_REQ_PARAMS: the new set (req.params points here) */
};

struct rtl_mbox {
	struct rtl_slot slot[RTL_MBOX_SLOTS];
	alignas(64) uint32_t head; /* producer only: next slot to post */
	alignas(64) uint32_t tail; /* consumer only: next slot to take */
};

void rtl_mbox_init(struct rtl_mbox *m);

/* Producer. Posts n requests (params[i] copied for CTL_REQ_PARAMS; may be
 * NULL otherwise) as one batch; the slot numbers go to idx[]. Returns 0, or
 * -1 when fewer than n slots are free (nothing posted). */
int rtl_mbox_post(struct rtl_mbox *m, const struct ctl_request *req,
		  const struct ctl_params *const *params, size_t n, uint32_t *idx);

/* Producer. If slot idx is DONE: copies its request (with the verdict) into
 * *out, frees the slot, returns true. */
bool rtl_mbox_collect(struct rtl_mbox *m, uint32_t idx, struct ctl_request *out);

/* Producer. The parameters a collected (or still pending) slot carried. */
const struct ctl_params *rtl_mbox_params(const struct rtl_mbox *m, uint32_t idx);

/* Consumer. Copies up to max posted requests into out[] (params pointers
 * aimed at the slots' copies) and their slot numbers into idx[]. */
size_t rtl_mbox_take(struct rtl_mbox *m, struct ctl_request *out, uint32_t *idx, size_t max);

/* Consumer. Writes the verdicts of taken requests back and marks them DONE. */
void rtl_mbox_finish(struct rtl_mbox *m, const struct ctl_request *done, const uint32_t *idx,
		     size_t n);

#endif
