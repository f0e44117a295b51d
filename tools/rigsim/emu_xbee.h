/*
 * emu_xbee.h - the emulated down-hole sensor and its XBee radio, pure: each
 * gyro sample becomes a down-hole payload (drivers/xbee/downhole.h) in an
 * XBee RX frame (configured type and API mode) queued for the serial line,
 * with the faults of the test hook injected at most one per frame; the
 * queue drains at the baud rate (10 bits per byte) into whatever writes the
 * wire (emu_pty.h): a frame queued on an idle line starts then, its last
 * byte leaves len * 10 / baud later (2.4 ms for 28 bytes at 115200 baud).
 *
 * Faults (per frame, one at most, drawn from the fault seed's own stream):
 *   garbage   a burst of 1..fault_garbage_max random bytes before the frame,
 *             never the delimiter 0x7E (a stray delimiter would start a
 *             false frame whose fate depends on the bytes after it: the
 *             parser's resynchronisation on delimiters is proven by the unit
 *             tests; here every injected fault must land in one counter);
 *   checksum  the checksum replaced by a wrong one that needs no escape;
 *   truncate  the frame cut after 1..len-1 of its wire bytes (never after an
 *             escape byte), so the next frame's delimiter ends it (the
 *             frame after a truncated one gets no garbage burst);
 *   drop      not sent at all (a radio dropout): a gap in the counter.
 * A corrupted, truncated or dropped frame's sample never reaches the
 * receiver, so its samples_missed counts all three. In API mode 2 every
 * fault lands in exactly one parser counter (garbage: bytes_discarded,
 * checksum: checksum_errors, truncate: aborted_frames). In mode 1 a
 * delimiter cannot be told from data, so the parser rescans a rejected
 * frame's bytes for a frame start and may count a data byte 0x7E inside it
 * as a further checksum or length error; truncation then shows as a
 * checksum or length error too. In both modes no good frame is lost.
 *
 * Invariants: no allocation, no I/O, bounded time per call (RT-safe); the
 * sample counter advances by one per sample whatever happens to its frame;
 * the queue never reorders or splits frames except by the truncate fault.
 */
#ifndef RTRIG_RIGSIM_EMU_XBEE_H
#define RTRIG_RIGSIM_EMU_XBEE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tools/rigsim/emu_schema.h"
#include "tools/rigsim/prng.h"

#define EMU_XBEE_QUEUE 16384          /* bytes: 1.4 s of the line at 115200 baud */
#define EMU_XBEE_SRC64 0x0013A20040A1B2C3ull /* the sensor radio's address */
#define EMU_XBEE_SRC16 0x1234

struct emu_xbee_counts {
	uint64_t samples, frames;
	uint64_t garbage_bursts, garbage_bytes;
	uint64_t bad_checksums, truncated, dropped;
	uint64_t overflows; /* frames not queued: no room */
	uint64_t merged;    /* gyro samples of a catch-up no frame carried (emu.c counts them:
			     * after a host stall only the latest is sent, and the counter,
			     * one per frame built, does not skip them) */
};

struct emu_xbee {
	int mode;
	uint8_t api_id;
	int rssi_dbm;
	double battery_v;
	double p_garbage, p_checksum, p_truncate, p_drop;
	int garbage_max;
	struct prng g;
	double bytes_per_ns;
	double credit;                /* bytes the line may carry now */
	uint32_t counter;             /* next sample's counter */
	bool after_truncate;          /* the last frame queued was cut short */
	uint8_t q[EMU_XBEE_QUEUE];
	size_t qhead, qlen;           /* ring: bytes [qhead, qhead + qlen) */
	struct emu_xbee_counts n;
};

void emu_xbee_init(struct emu_xbee *x, const struct emu_params *p);

/* Queues the frame of one gyro sample (faults applied). */
void emu_xbee_sample(struct emu_xbee *x, double omega2_rad_s, double domega2_rad_s2);

/* Adds dt_ns of line time; returns how many queued bytes may go now. */
size_t emu_xbee_due(struct emu_xbee *x, int64_t dt_ns);

/* The next contiguous queued bytes (up to max); *p points into the queue. */
size_t emu_xbee_peek(const struct emu_xbee *x, const uint8_t **p, size_t max);

/* n bytes went on the wire (n <= what emu_xbee_peek returned). */
void emu_xbee_sent(struct emu_xbee *x, size_t n);

/* Empties the queue (the reader fell behind and the line was flushed). */
void emu_xbee_flush(struct emu_xbee *x);

#endif
