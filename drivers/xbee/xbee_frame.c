/*
 * xbee_frame.c - the XBee API frame parser and encoder (see xbee_frame.h).
 */
#include <string.h>

#include "drivers/xbee/xbee_frame.h"

int xb_parser_init(struct xb_parser *p, int mode)
{
	if (mode != 1 && mode != 2)
		return -1;
	memset(p, 0, sizeof *p);
	p->mode = mode;
	p->st = XB_WAIT;
	return 0;
}

static void restart(struct xb_parser *p)
{
	p->st = XB_WAIT;
	p->escaped = 0;
	p->nraw = 0;
}

static void begin(struct xb_parser *p)
{
	p->st = XB_LEN_HI;
	p->escaped = 0;
	p->len = p->got = 0;
	p->sum = 0;
	p->nraw = 0;
	if (p->mode == 1)
		p->raw[p->nraw++] = XB_DELIM;
}

/* One unescaped byte of a frame after its delimiter. Returns 1 when a good
 * frame is complete (in *f), -1 when the frame is bad, 0 otherwise. */
static int step(struct xb_parser *p, uint8_t b, struct xb_frame *f)
{
	switch (p->st) {
	case XB_WAIT:
		return 0;
	case XB_LEN_HI:
		p->len = (uint16_t)(b << 8);
		p->st = XB_LEN_LO;
		return 0;
	case XB_LEN_LO:
		p->len |= b;
		if (p->len == 0 || p->len > XB_MAX_DATA) {
			p->c.length_errors++;
			return -1;
		}
		p->st = XB_DATA;
		return 0;
	case XB_DATA:
		p->buf[p->got++] = b;
		p->sum = (uint8_t)(p->sum + b);
		if (p->got == p->len)
			p->st = XB_SUM;
		return 0;
	case XB_SUM:
		if ((uint8_t)(p->sum + b) != 0xFF) {
			p->c.checksum_errors++;
			return -1;
		}
		f->api_id = p->buf[0];
		f->len = (uint16_t)(p->len - 1);
		memcpy(f->data, p->buf + 1, f->len);
		p->c.frames_ok++;
		return 1;
	}
	return -1;
}

/* Mode 2: escapes and delimiters, then step(). */
static size_t feed_escaped(struct xb_parser *p, uint8_t b, xb_frame_fn fn, void *arg,
			   struct xb_frame *f)
{
	if (b == XB_DELIM) {
		if (p->st != XB_WAIT) {
			p->c.aborted_frames++;
			p->c.bytes_discarded += 1u + (p->got > 0 ? p->got : 0) + (p->st > XB_LEN_LO ? 2 : 0);
			if (p->escaped)
				p->c.escape_errors++;
		}
		begin(p);
		return 0;
	}
	if (p->st == XB_WAIT) {
		p->c.bytes_discarded++;
		return 0;
	}
	if (p->escaped) {
		p->escaped = 0;
		b ^= 0x20;
	} else if (b == XB_ESC) {
		p->escaped = 1;
		return 0;
	}
	int r = step(p, b, f);
	if (r == 0)
		return 0;
	if (r > 0) {
		fn(arg, f);
		restart(p);
		return 1;
	}
	p->c.bytes_discarded += 3u + p->got + (p->st == XB_SUM ? 1u : 0u);
	restart(p);
	return 0;
}

/*
 * Mode 1: no escapes; a bad frame is rescanned after its delimiter. The
 * bytes still to read wait in p->q: a rejected frame's bytes (but its
 * delimiter) go back to the front of it. Bound: nraw + queued bytes only
 * ever shrinks within a call (a byte moves from the queue to raw or is
 * dropped; a rejection moves raw back minus its delimiter), so the queue
 * holds at most one frame plus one byte.
 */
static size_t feed_plain(struct xb_parser *p, uint8_t first, xb_frame_fn fn, void *arg,
			 struct xb_frame *f)
{
	size_t frames = 0;
	uint16_t qh = 0, qn = 0;
	p->q[qn++] = first;
	while (qh < qn) {
		uint8_t b = p->q[qh++];
		if (p->st == XB_WAIT) {
			if (b == XB_DELIM)
				begin(p);
			else
				p->c.bytes_discarded++;
			continue;
		}
		p->raw[p->nraw++] = b;
		int r = step(p, b, f);
		if (r > 0) {
			fn(arg, f);
			frames++;
			restart(p);
		} else if (r < 0) {
			/* queue := raw[1..nraw) ++ q[qh..qn) */
			uint16_t back = (uint16_t)(p->nraw - 1), rest = (uint16_t)(qn - qh);
			memmove(p->q + back, p->q + qh, rest);
			memcpy(p->q, p->raw + 1, back);
			qh = 0;
			qn = (uint16_t)(back + rest);
			p->c.bytes_discarded++; /* the false delimiter */
			restart(p);
		}
	}
	return frames;
}

size_t xb_parser_feed(struct xb_parser *p, const uint8_t *bytes, size_t n, xb_frame_fn on_frame,
		      void *arg)
{
	struct xb_frame f;
	size_t frames = 0;
	for (size_t i = 0; i < n; i++)
		frames += p->mode == 2 ? feed_escaped(p, bytes[i], on_frame, arg, &f)
				       : feed_plain(p, bytes[i], on_frame, arg, &f);
	return frames;
}

static size_t put(int mode, uint8_t b, uint8_t *out, size_t at, size_t cap)
{
	if (mode == 2 && (b == XB_DELIM || b == XB_ESC || b == XB_XON || b == XB_XOFF)) {
		if (at + 2 > cap)
			return 0;
		out[at] = XB_ESC;
		out[at + 1] = (uint8_t)(b ^ 0x20);
		return at + 2;
	}
	if (at + 1 > cap)
		return 0;
	out[at] = b;
	return at + 1;
}

size_t xb_frame_encode(int mode, uint8_t api_id, const uint8_t *data, size_t len, uint8_t *out,
		       size_t cap)
{
	if ((mode != 1 && mode != 2) || len + 1 > XB_MAX_DATA || cap < 1)
		return 0;
	size_t at = 0;
	out[at++] = XB_DELIM;
	uint16_t flen = (uint16_t)(len + 1);
	uint8_t sum = api_id;
	if (!(at = put(mode, (uint8_t)(flen >> 8), out, at, cap)) ||
	    !(at = put(mode, (uint8_t)flen, out, at, cap)) || !(at = put(mode, api_id, out, at, cap)))
		return 0;
	for (size_t i = 0; i < len; i++) {
		sum = (uint8_t)(sum + data[i]);
		if (!(at = put(mode, data[i], out, at, cap)))
			return 0;
	}
	return put(mode, (uint8_t)(0xFF - sum), out, at, cap);
}
