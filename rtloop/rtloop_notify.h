/*
 * rtloop_notify.h - systemd notification (sd_notify) for rtloop: READY=1
 * once the control cycle runs, STATUS= lines, STOPPING=1, and the watchdog
 * fed only while the control thread makes progress.
 *
 * Watchdog rule: the non-real-time thread calls rtl_notify_tick() often
 * (every main-loop turn); every quarter of WATCHDOG_USEC it sends WATCHDOG=1
 * if and only if the control thread's cycle counter advanced since the
 * previous kick. A stalled control thread (or a stalled main loop) thus lets
 * systemd's watchdog fire.
 *
 * Invariants: without NOTIFY_SOCKET every call is a no-op; failures of
 * sd_notify are reported once on stderr and never stop rtloop.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_NOTIFY_H
#define RTRIG_RTLOOP_RTLOOP_NOTIFY_H

#include <stdbool.h>
#include <stdint.h>

struct rtl_notify {
	uint64_t watchdog_ns;     /* 0: no watchdog requested */
	int64_t next_kick_ns;
	uint64_t last_cycles;     /* cycle count at the last kick */
	bool stalled_said;        /* the stall was reported */
	bool failed_said;
};

void rtl_notify_init(struct rtl_notify *n);

/* READY=1 with a STATUS line. */
void rtl_notify_ready(struct rtl_notify *n, const char *status);

/* A STATUS= line. */
void rtl_notify_status(struct rtl_notify *n, const char *status);

void rtl_notify_stopping(struct rtl_notify *n);

/* Feeds the watchdog if due and cycles advanced. */
void rtl_notify_tick(struct rtl_notify *n, int64_t now_ns, uint64_t cycles);

#endif
