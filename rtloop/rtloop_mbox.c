/*
 * rtloop_mbox.c - the request ring between the socket thread and the
 * control cycle (see rtloop_mbox.h for the slot states and the barrier
 * pairs [P1]/[C1] and [C2]/[P2]).
 */
#include <string.h>

#include "rtloop/rtloop_mbox.h"

#define MASK (RTL_MBOX_SLOTS - 1)
_Static_assert((RTL_MBOX_SLOTS & MASK) == 0, "slots: a power of two");

void rtl_mbox_init(struct rtl_mbox *m)
{
	memset(m, 0, sizeof *m); /* touches every page */
	for (uint32_t i = 0; i < RTL_MBOX_SLOTS; i++)
		atomic_init(&m->slot[i].state, RTL_SLOT_FREE);
	m->head = m->tail = 0;
}

int rtl_mbox_post(struct rtl_mbox *m, const struct ctl_request *req,
		  const struct ctl_params *const *params, size_t n, uint32_t *idx)
{
	if (n == 0 || n > RTL_MBOX_SLOTS)
		return -1;
	for (size_t i = 0; i < n; i++) {
		/* only the producer stores FREE: relaxed */
		uint32_t st = atomic_load_explicit(&m->slot[(m->head + i) & MASK].state,
						   memory_order_relaxed);
		if (st != RTL_SLOT_FREE)
			return -1;
	}
	for (size_t i = 0; i < n; i++) {
		uint32_t k = (m->head + (uint32_t)i) & MASK;
		struct rtl_slot *s = &m->slot[k];
		s->req = req[i];
		s->req.result = CTL_OK;
		s->req.reason = NULL;
		s->req.cause = CTL_CAUSE_NONE;
		if (req[i].kind == CTL_REQ_PARAMS && params && params[i]) {
			s->params = *params[i];
			s->req.params = &s->params;
		} else {
			s->req.params = NULL;
		}
		idx[i] = k;
	}
	/* last slot first, the batch's first slot last: the consumer cannot
	 * start the batch before all of it is posted */
	for (size_t i = n; i-- > 0;)
		/* [P1] pairs with [C1] */
		atomic_store_explicit(&m->slot[idx[i]].state, RTL_SLOT_POSTED, memory_order_release);
	m->head += (uint32_t)n;
	return 0;
}

bool rtl_mbox_collect(struct rtl_mbox *m, uint32_t idx, struct ctl_request *out)
{
	struct rtl_slot *s = &m->slot[idx & MASK];
	/* [P2] pairs with [C2] */
	if (atomic_load_explicit(&s->state, memory_order_acquire) != RTL_SLOT_DONE)
		return false;
	*out = s->req;
	/* relaxed: the consumer never reads a slot after DONE, and this
	 * thread is the one that will post into it next */
	atomic_store_explicit(&s->state, RTL_SLOT_FREE, memory_order_relaxed);
	return true;
}

const struct ctl_params *rtl_mbox_params(const struct rtl_mbox *m, uint32_t idx)
{
	return &m->slot[idx & MASK].params;
}

size_t rtl_mbox_take(struct rtl_mbox *m, struct ctl_request *out, uint32_t *idx, size_t max)
{
	size_t n = 0;
	while (n < max && n < RTL_MBOX_SLOTS) {
		uint32_t k = m->tail & MASK;
		struct rtl_slot *s = &m->slot[k];
		/* [C1] pairs with [P1] */
		if (atomic_load_explicit(&s->state, memory_order_acquire) != RTL_SLOT_POSTED)
			break;
		out[n] = s->req;
		idx[n] = k;
		n++;
		m->tail++;
	}
	return n;
}

void rtl_mbox_finish(struct rtl_mbox *m, const struct ctl_request *done, const uint32_t *idx,
		     size_t n)
{
	for (size_t i = 0; i < n; i++) {
		struct rtl_slot *s = &m->slot[idx[i] & MASK];
		s->req.result = done[i].result;
		s->req.reason = done[i].reason;
		s->req.cause = done[i].cause;
		/* [C2] pairs with [P2] */
		atomic_store_explicit(&s->state, RTL_SLOT_DONE, memory_order_release);
	}
}
