/*
 * emu_xbee.c - the emulated down-hole sensor's frames, faults and line
 * pacing (see emu_xbee.h).
 */
#include <string.h>

#include "drivers/xbee/downhole.h"
#include "drivers/xbee/xbee_frame.h"
#include "drivers/xbee/xbee_rx.h"
#include "tools/rigsim/emu_xbee.h"

#define LINE_BITS_PER_BYTE 10.0 /* start, 8 data, stop */
#define LOW_BATTERY_V 3.3

void emu_xbee_init(struct emu_xbee *x, const struct emu_params *p)
{
	memset(x, 0, sizeof *x);
	x->mode = p->xbee_api_mode;
	x->api_id = emu_frame_types[p->xbee_frame_type];
	x->rssi_dbm = p->xbee_rssi_dbm;
	x->battery_v = p->battery_v;
	x->p_garbage = p->fault_garbage_p;
	x->p_checksum = p->fault_checksum_p;
	x->p_truncate = p->fault_truncate_p;
	x->p_drop = p->fault_drop_p;
	x->garbage_max = p->fault_garbage_max;
	prng_seed(&x->g, (uint64_t)p->fault_seed);
	x->bytes_per_ns = (double)p->xbee_baud / LINE_BITS_PER_BYTE * 1e-9;
}

static int special(uint8_t b)
{
	return b == XB_DELIM || b == XB_ESC || b == XB_XON || b == XB_XOFF;
}

static size_t room(const struct emu_xbee *x)
{
	return EMU_XBEE_QUEUE - x->qlen;
}

static void put(struct emu_xbee *x, const uint8_t *b, size_t n)
{
	for (size_t i = 0; i < n; i++)
		x->q[(x->qhead + x->qlen + i) % EMU_XBEE_QUEUE] = b[i];
	x->qlen += n;
}

/* Replaces the checksum at the end of wire[0..n) by a wrong one needing no
 * escape; returns the new length. */
static size_t corrupt_checksum(int mode, uint8_t *wire, size_t n)
{
	size_t at = n - 1;
	uint8_t good = wire[at];
	if (mode == 2 && n >= 2 && wire[n - 2] == XB_ESC) {
		at = n - 2;
		good = (uint8_t)(wire[n - 1] ^ 0x20);
	}
	uint8_t bad = good;
	for (unsigned d = 1; d < 256; d++) {
		bad = (uint8_t)(good ^ d);
		if (!special(bad))
			break;
	}
	wire[at] = bad;
	return at + 1;
}

void emu_xbee_sample(struct emu_xbee *x, double omega2_rad_s, double domega2_rad_s2)
{
	struct dh_sample s = {
		.version = DH_VERSION,
		.status = (uint8_t)(DH_STATUS_GYRO_OK |
				    (x->battery_v < LOW_BATTERY_V ? DH_STATUS_LOW_BATTERY : 0)),
		.counter = x->counter++,
		.omega2_rad_s = omega2_rad_s,
		.domega2_rad_s2 = domega2_rad_s2,
		.battery_v = x->battery_v,
	};
	x->n.samples++;
	uint8_t payload[DH_PAYLOAD_BYTES];
	dh_encode(&s, payload);
	struct xb_rx rx = { .api_id = x->api_id, .src64 = EMU_XBEE_SRC64, .src16 = EMU_XBEE_SRC16,
			    .rssi_dbm = x->rssi_dbm, .options = 0x01, .data = payload,
			    .len = DH_PAYLOAD_BYTES };
	uint8_t data[XB_MAX_DATA];
	size_t len = xb_rx_encode(&rx, data, sizeof data);
	uint8_t wire[XB_MAX_WIRE];
	size_t n = xb_frame_encode(x->mode, x->api_id, data, len, wire, sizeof wire);

	double u = prng_uniform_pos(&x->g);
	double c1 = x->p_garbage, c2 = c1 + x->p_checksum, c3 = c2 + x->p_truncate,
	       c4 = c3 + x->p_drop;
	uint8_t junk[4096];
	size_t njunk = 0;
	enum { NONE, GARBAGE, CHECKSUM, TRUNCATE, DROP } fault = NONE;
	if (u <= c1)
		fault = GARBAGE;
	else if (u <= c2)
		fault = CHECKSUM;
	else if (u <= c3)
		fault = TRUNCATE;
	else if (u <= c4)
		fault = DROP;
	if (fault == GARBAGE && x->after_truncate)
		fault = NONE; /* the truncated frame before must end at our delimiter */
	switch (fault) {
	case GARBAGE:
		njunk = 1 + (size_t)(prng_next(&x->g) % (uint64_t)x->garbage_max);
		for (size_t i = 0; i < njunk; i++) {
			uint8_t b;
			do
				b = (uint8_t)prng_next(&x->g);
			while (b == XB_DELIM);
			junk[i] = b;
		}
		break;
	case CHECKSUM:
		n = corrupt_checksum(x->mode, wire, n);
		break;
	case TRUNCATE: {
		size_t cut = 1 + (size_t)(prng_next(&x->g) % (uint64_t)(n - 1));
		if (wire[cut - 1] == XB_ESC && x->mode == 2)
			cut--;
		n = cut;
		break;
	}
	case DROP:
		x->n.dropped++;
		return;
	case NONE:
		break;
	}
	if (njunk + n > room(x)) {
		x->n.overflows++;
		return;
	}
	if (x->qlen == 0)
		x->credit = 0; /* an idle line: the first byte starts now, not earlier */
	put(x, junk, njunk);
	put(x, wire, n);
	x->after_truncate = fault == TRUNCATE;
	switch (fault) {
	case GARBAGE:
		x->n.garbage_bursts++;
		x->n.garbage_bytes += njunk;
		x->n.frames++;
		break;
	case CHECKSUM: x->n.bad_checksums++; break;
	case TRUNCATE: x->n.truncated++; break;
	default: x->n.frames++; break;
	}
}

size_t emu_xbee_due(struct emu_xbee *x, int64_t dt_ns)
{
	x->credit += (double)dt_ns * x->bytes_per_ns;
	size_t due = (size_t)x->credit;
	return due < x->qlen ? due : x->qlen;
}

size_t emu_xbee_peek(const struct emu_xbee *x, const uint8_t **p, size_t max)
{
	size_t contiguous = EMU_XBEE_QUEUE - x->qhead;
	size_t n = x->qlen < contiguous ? x->qlen : contiguous;
	*p = x->q + x->qhead;
	return n < max ? n : max;
}

void emu_xbee_sent(struct emu_xbee *x, size_t n)
{
	x->qhead = (x->qhead + n) % EMU_XBEE_QUEUE;
	x->qlen -= n;
	x->credit -= (double)n;
	if (x->credit < 0)
		x->credit = 0;
}

void emu_xbee_flush(struct emu_xbee *x)
{
	x->qhead = 0;
	x->qlen = 0;
}
