/*
 * rt_snap.h - a seqlocked snapshot: one thread (typically the real-time one)
 * publishes a small record of 64-bit words; any thread reads a consistent
 * copy without a lock, and the writer never waits.
 *
 * Protocol (seqlock, C11 atomics; every word of the record is an atomic so
 * the protocol is data-race free and ThreadSanitizer can check it):
 *   writer: seq <- seq + 1 (odd: writing)       relaxed store
 *           fence(release)                       [W1] pairs with [R2]
 *           words <- record                      relaxed stores
 *           seq <- seq + 1 (even: complete)      release store [W2] pairs with [R1]
 *   reader: s1 <- seq                            acquire load [R1] pairs with [W2]
 *           (odd: the writer is inside; retry)
 *           copy <- words                        relaxed loads
 *           fence(acquire)                       [R2] pairs with [W1]
 *           s2 <- seq                            relaxed load
 *           s1 == s2: the copy is consistent; else retry
 * [R1]/[W2]: a reader that sees an even seq also sees every word stored
 * before it. [W1]/[R2]: if the reader's copy contains any word of a later
 * write, it also sees that write's odd seq in s2, and retries.
 *
 * Invariants
 *  - One writer per snapshot; rt_snap_write() is wait-free, makes no system
 *    call and allocates nothing.
 *  - rt_snap_read() retries a bounded number of times (a writer preempted
 *    inside its write, when both run at the same priority, cannot hang the
 *    reader): it returns false if no consistent copy was obtained.
 */
#ifndef RTRIG_RTLOOP_RT_SNAP_H
#define RTRIG_RTLOOP_RT_SNAP_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define RT_SNAP_WORDS 24 /* largest record: 192 bytes */

struct rt_snap {
	_Atomic uint32_t seq;
	_Atomic uint64_t w[RT_SNAP_WORDS];
};

void rt_snap_init(struct rt_snap *s);

/* Publishes bytes (a multiple of 8, at most 8 * RT_SNAP_WORDS) from rec. */
void rt_snap_write(struct rt_snap *s, const void *rec, size_t bytes);

/* Copies the latest complete record into rec. False when a consistent copy
 * could not be had within the retry bound (rec is then unspecified). */
bool rt_snap_read(const struct rt_snap *s, void *rec, size_t bytes);

#endif
