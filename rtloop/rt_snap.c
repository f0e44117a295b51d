/*
 * rt_snap.c - the seqlocked snapshot (see rt_snap.h for the protocol and
 * the pairing of its barriers [W1]/[R2] and [W2]/[R1]).
 */
#include <sched.h>
#include <string.h>

#include "rtloop/rt_snap.h"

#define READ_TRIES 1000

void rt_snap_init(struct rt_snap *s)
{
	atomic_init(&s->seq, 0);
	for (int i = 0; i < RT_SNAP_WORDS; i++)
		atomic_init(&s->w[i], 0);
}

void rt_snap_write(struct rt_snap *s, const void *rec, size_t bytes)
{
	size_t n = bytes / 8;
	if (n > RT_SNAP_WORDS)
		n = RT_SNAP_WORDS;
	uint32_t seq = atomic_load_explicit(&s->seq, memory_order_relaxed);
	atomic_store_explicit(&s->seq, seq + 1, memory_order_relaxed);
	/* [W1] pairs with [R2]: the odd seq is ordered before the words */
	atomic_thread_fence(memory_order_release);
	const unsigned char *p = rec;
	for (size_t i = 0; i < n; i++) {
		uint64_t w;
		memcpy(&w, p + 8 * i, 8);
		atomic_store_explicit(&s->w[i], w, memory_order_relaxed);
	}
	/* [W2] pairs with [R1]: the words are ordered before the even seq */
	atomic_store_explicit(&s->seq, seq + 2, memory_order_release);
}

bool rt_snap_read(const struct rt_snap *s, void *rec, size_t bytes)
{
	size_t n = bytes / 8;
	if (n > RT_SNAP_WORDS)
		n = RT_SNAP_WORDS;
	unsigned char *p = rec;
	for (int t = 0; t < READ_TRIES; t++) {
		/* [R1] pairs with [W2] */
		uint32_t s1 = atomic_load_explicit(&s->seq, memory_order_acquire);
		if (s1 & 1) {
			if (t > 100)
				sched_yield(); /* let a preempted writer finish */
			continue;
		}
		for (size_t i = 0; i < n; i++) {
			uint64_t w = atomic_load_explicit(&s->w[i], memory_order_relaxed);
			memcpy(p + 8 * i, &w, 8);
		}
		/* [R2] pairs with [W1] */
		atomic_thread_fence(memory_order_acquire);
		uint32_t s2 = atomic_load_explicit(&s->seq, memory_order_relaxed);
		if (s1 == s2)
			return true;
	}
	return false;
}
