/*
 * xbeed_link.h - the pure part of xbeed: bytes from the serial port in,
 * `xbee` channel records (shm/channels.h, struct ch_xbee_rec) out. No
 * allocation, no I/O, no clock: the caller passes every time.
 *
 * The bytes go through an XBee API frame parser (xbee_frame.h, mode 1 or 2);
 * each good frame is decoded as a receive frame (xbee_rx.h: 0x90, 0x91,
 * 0x80, 0x81) and its RF data as the down-hole payload (downhole.h). Every
 * sample becomes one record, handed to the publish callback.
 *
 * Records and link states (ch_xbee_rec.link_state):
 *   UP           each sample: its values, h.t_ns = the time its bytes were
 *                delivered (rx_ns of xbeed_link_feed).
 *   NO_DATA      published once, by xbeed_link_check(), when no sample
 *                arrived for no_data_ns since the last sample, the start or
 *                the device's reopening; the last sample's values are kept.
 *   DEVICE_LOST  published once by xbeed_link_lost() (device_losses + 1);
 *                after xbeed_link_opened() the link waits for data again
 *                (NO_DATA follows if none comes within no_data_ns).
 *
 * Counters (all since init, never reset):
 *   frames_ok, checksum_errors, length_errors, bytes_discarded,
 *   frames_aborted, escape_errors: the parser's (xb_counters). frames_ok
 *   counts every frame with a good checksum, so
 *   frames_ok = samples + unknown_frames + payload_errors.
 *   unknown_frames: good frames of another type than the four, or too short
 *   for their type's header (XB_RX_TOO_SHORT).
 *   payload_errors: RF data that dh_decode refused (length or version).
 *   samples_missed: gaps in the sensor's sample counter: for consecutive
 *   samples d = counter - previous (u32, so the counter's wrap is no gap);
 *   1 < d < 2^31 adds d - 1. d = 0 (a repeated sample) and d >= 2^31 (the
 *   counter went back: the sensor restarted) add nothing and the count
 *   resumes from the new value. The first sample after init or after a
 *   device loss is never a gap.
 *   device_losses: calls of xbeed_link_lost().
 *
 * Invariants
 *  - Every record published carries the counters as they stand at that
 *    moment; feeding a stream whole or in pieces of any size (with the same
 *    rx_ns) publishes identical records.
 *  - The callback runs inside xbeed_link_feed / _check / _lost only; the
 *    record it gets is valid for the call.
 */
#ifndef RTRIG_DRIVERS_XBEE_XBEED_LINK_H
#define RTRIG_DRIVERS_XBEE_XBEED_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "drivers/xbee/xbee_frame.h"
#include "shm/channels.h"

typedef void (*xbeed_publish_fn)(void *arg, const struct ch_xbee_rec *rec);

struct xbeed_link {
	struct xb_parser parser;
	struct ch_xbee_rec rec;   /* current state: the last sample's values, counters */
	xbeed_publish_fn publish;
	void *arg;
	int64_t rx_ns;            /* delivery time of the bytes being fed */
	int64_t since_ns;         /* last sample, start or reopening: no-data reference */
	bool state_said;          /* the current link_state's record was published */
	bool have_counter;        /* a previous sample counter to judge gaps by */
	uint64_t samples;         /* sample records published */
};

/* api_mode 1 or 2; now_ns starts the no-data clock. 0, or -1 for another mode. */
int xbeed_link_init(struct xbeed_link *l, int api_mode, int64_t now_ns, xbeed_publish_fn publish,
		    void *arg);

/* Feeds n bytes delivered at rx_ns. Returns the sample records published. */
size_t xbeed_link_feed(struct xbeed_link *l, const uint8_t *bytes, size_t n, int64_t rx_ns);

/* Publishes the NO_DATA record when it is due (see above). True when it did. */
bool xbeed_link_check(struct xbeed_link *l, int64_t now_ns, int64_t no_data_ns);

/* The serial device went away: device_losses + 1, DEVICE_LOST published. */
void xbeed_link_lost(struct xbeed_link *l, int64_t now_ns);

/* The device is open again: the link waits for data from now_ns. */
void xbeed_link_opened(struct xbeed_link *l, int64_t now_ns);

/* CH_XBEE_LINK_UP, _NO_DATA or _DEVICE_LOST. Before the first sample the
 * link is NO_DATA (published only once no_data_ns have passed). */
uint32_t xbeed_link_state(const struct xbeed_link *l);

#endif
