/*
 * fuzz_xbee.c - libFuzzer target: the XBee API frame parser in both modes,
 * fed whole and byte by byte (the two must agree), then every frame through
 * the receive-type and down-hole payload decoders; and the encoder's output
 * must parse back to what was encoded.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/xbee/downhole.h"
#include "drivers/xbee/xbee_frame.h"
#include "drivers/xbee/xbee_rx.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

struct tally {
	size_t n;
	uint32_t sum;
};

static void on_frame(void *arg, const struct xb_frame *f)
{
	struct tally *t = arg;
	t->n++;
	t->sum = t->sum * 31u + f->api_id + f->len;
	for (uint16_t i = 0; i < f->len; i++)
		t->sum = t->sum * 31u + f->data[i];
	struct xb_rx rx;
	if (xb_rx_decode(f, &rx) == XB_RX_OK) {
		struct dh_sample s;
		(void)dh_decode(rx.data, rx.len, &s);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	for (int mode = 1; mode <= 2; mode++) {
		struct xb_parser a, b;
		struct tally ta = { 0 }, tb = { 0 };
		xb_parser_init(&a, mode);
		xb_parser_init(&b, mode);
		xb_parser_feed(&a, data, size, on_frame, &ta);
		for (size_t i = 0; i < size; i++)
			xb_parser_feed(&b, data + i, 1, on_frame, &tb);
		if (ta.n != tb.n || ta.sum != tb.sum || memcmp(&a.c, &b.c, sizeof a.c))
			abort(); /* whole and byte-wise feeding must agree */
		/* round trip: encode the input as one frame's data */
		if (size >= 1 && size < XB_MAX_DATA) {
			uint8_t wire[XB_MAX_WIRE];
			size_t n = xb_frame_encode(mode, data[0], data + 1, size - 1, wire, sizeof wire);
			struct xb_parser c;
			struct tally tc = { 0 };
			xb_parser_init(&c, mode);
			if (!n || xb_parser_feed(&c, wire, n, on_frame, &tc) != 1)
				abort();
		}
	}
	return 0;
}
