/*
 * xbee_frame.h - XBee API frames, byte by byte: a pure parser (bytes in,
 * frames out, no I/O) and the matching encoder.
 *
 * Frame: 0x7E, length (2 bytes, big-endian: bytes of frame data), frame data
 * (API identifier + fields), checksum (0xFF - low byte of the sum of the
 * frame data). API mode 2 escapes 0x7E, 0x7D, 0x11 and 0x13 everywhere after
 * the start delimiter (length and checksum included) as 0x7D, byte ^ 0x20.
 *
 * Invariants
 *  - The parser takes any byte sequence: it never reads or writes outside
 *    its fixed buffer, never fails, and counts every byte it could not use.
 *  - Resynchronisation on any delimiter: in mode 2 a 0x7E can only start a
 *    frame, so one inside a frame abandons it; in mode 1 a 0x7E may be data,
 *    so a frame that fails its checksum or length check is rescanned from
 *    the byte after its delimiter for the next one: no good frame that
 *    follows garbage is lost.
 *  - Whole-stream and byte-at-a-time feeding give the same frames and
 *    counters.
 */
#ifndef RTRIG_DRIVERS_XBEE_FRAME_H
#define RTRIG_DRIVERS_XBEE_FRAME_H

#include <stddef.h>
#include <stdint.h>

#define XB_DELIM 0x7E
#define XB_ESC 0x7D
#define XB_XON 0x11
#define XB_XOFF 0x13
#define XB_MAX_DATA 256 /* frame data bytes accepted (API id + fields) */
#define XB_MAX_WIRE (4 + 2 * (2 + XB_MAX_DATA + 1)) /* worst case, escaped */

struct xb_counters {
	uint64_t frames_ok;
	uint64_t checksum_errors;
	uint64_t length_errors;   /* length 0 or above XB_MAX_DATA */
	uint64_t escape_errors;   /* mode 2: 0x7D followed by a delimiter */
	uint64_t aborted_frames;  /* mode 2: a delimiter inside a frame */
	uint64_t bytes_discarded; /* outside any frame, or in a rejected one (mode 2:
				   * a rejected frame's bytes counted unescaped) */
};

struct xb_frame {
	uint8_t api_id;
	uint16_t len;           /* bytes in data (after the API identifier) */
	uint8_t data[XB_MAX_DATA];
};

enum xb_state { XB_WAIT, XB_LEN_HI, XB_LEN_LO, XB_DATA, XB_SUM };

struct xb_parser {
	int mode; /* 1 or 2 */
	enum xb_state st;
	int escaped;
	uint16_t len, got;
	uint8_t sum;
	uint8_t buf[XB_MAX_DATA];
	/* mode 1: the raw bytes of the frame being read, delimiter first, for
	 * rescanning when it turns out bad */
	uint8_t raw[3 + XB_MAX_DATA + 1];
	uint16_t nraw;
	uint8_t q[2 * (3 + XB_MAX_DATA + 1)]; /* mode 1: bytes to read again */
	struct xb_counters c;
};

/* mode: 1 (unescaped) or 2 (escaped). Returns 0, or -1 for another mode. */
int xb_parser_init(struct xb_parser *p, int mode);

/*
 * Feeds n bytes; calls on_frame for each good frame, in order. Returns the
 * number of frames delivered.
 */
typedef void (*xb_frame_fn)(void *arg, const struct xb_frame *f);
size_t xb_parser_feed(struct xb_parser *p, const uint8_t *bytes, size_t n, xb_frame_fn on_frame,
		      void *arg);

/*
 * Encodes a frame (API id + data of len bytes) in mode 1 or 2 into out
 * (XB_MAX_WIRE bytes is always enough). Returns the bytes written, or 0 if
 * len is too long or the mode unknown.
 */
size_t xb_frame_encode(int mode, uint8_t api_id, const uint8_t *data, size_t len, uint8_t *out,
		       size_t cap);

#endif
