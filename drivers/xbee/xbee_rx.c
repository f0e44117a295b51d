/*
 * xbee_rx.c - receive frame decoding (see xbee_rx.h). Field layouts from
 * Digi's XBee API documentation; every length is checked before a read.
 */
#include <stddef.h>

#include "drivers/xbee/xbee_rx.h"

static uint64_t be64(const uint8_t *p)
{
	uint64_t v = 0;
	for (int i = 0; i < 8; i++)
		v = v << 8 | p[i];
	return v;
}

static uint16_t be16(const uint8_t *p)
{
	return (uint16_t)(p[0] << 8 | p[1]);
}

enum xb_rx_result xb_rx_decode(const struct xb_frame *f, struct xb_rx *rx)
{
	const uint8_t *d = f->data;
	uint16_t hdr;
	*rx = (struct xb_rx){ .api_id = f->api_id, .src16 = 0xFFFE };
	switch (f->api_id) {
	case XB_RX_ZIGBEE: /* src64(8) src16(2) options(1) data */
		hdr = 11;
		if (f->len < hdr)
			return XB_RX_TOO_SHORT;
		rx->src64 = be64(d);
		rx->src16 = be16(d + 8);
		rx->options = d[10];
		break;
	case XB_RX_EXPLICIT: /* src64(8) src16(2) srcep(1) dstep(1) cluster(2) profile(2) options(1) */
		hdr = 17;
		if (f->len < hdr)
			return XB_RX_TOO_SHORT;
		rx->src64 = be64(d);
		rx->src16 = be16(d + 8);
		rx->options = d[16];
		break;
	case XB_RX_64: /* src64(8) rssi(1) options(1) data */
		hdr = 10;
		if (f->len < hdr)
			return XB_RX_TOO_SHORT;
		rx->src64 = be64(d);
		rx->has_rssi = true;
		rx->rssi_dbm = -(int)d[8];
		rx->options = d[9];
		break;
	case XB_RX_16: /* src16(2) rssi(1) options(1) data */
		hdr = 4;
		if (f->len < hdr)
			return XB_RX_TOO_SHORT;
		rx->src16 = be16(d);
		rx->has_rssi = true;
		rx->rssi_dbm = -(int)d[2];
		rx->options = d[3];
		break;
	default:
		return XB_RX_UNKNOWN_TYPE;
	}
	rx->data = d + hdr;
	rx->len = (uint16_t)(f->len - hdr);
	return XB_RX_OK;
}

static void put_be(uint8_t *p, uint64_t v, int n)
{
	for (int i = n - 1; i >= 0; i--, v >>= 8)
		p[i] = (uint8_t)v;
}

size_t xb_rx_encode(const struct xb_rx *rx, uint8_t *out, size_t cap)
{
	size_t hdr;
	switch (rx->api_id) {
	case XB_RX_ZIGBEE: hdr = 11; break;
	case XB_RX_EXPLICIT: hdr = 17; break;
	case XB_RX_64: hdr = 10; break;
	case XB_RX_16: hdr = 4; break;
	default: return 0;
	}
	if (hdr + rx->len > cap)
		return 0;
	uint8_t rssi = (uint8_t)(rx->rssi_dbm < -255 ? 255 : rx->rssi_dbm > 0 ? 0 : -rx->rssi_dbm);
	switch (rx->api_id) {
	case XB_RX_ZIGBEE:
		put_be(out, rx->src64, 8);
		put_be(out + 8, rx->src16, 2);
		out[10] = rx->options;
		break;
	case XB_RX_EXPLICIT:
		put_be(out, rx->src64, 8);
		put_be(out + 8, rx->src16, 2);
		out[10] = 0xE8; /* source endpoint: Digi data */
		out[11] = 0xE8; /* destination endpoint */
		put_be(out + 12, 0x0011, 2); /* cluster: transparent serial data */
		put_be(out + 14, 0xC105, 2); /* profile: Digi */
		out[16] = rx->options;
		break;
	case XB_RX_64:
		put_be(out, rx->src64, 8);
		out[8] = rssi;
		out[9] = rx->options;
		break;
	default: /* XB_RX_16 */
		put_be(out, rx->src16, 2);
		out[2] = rssi;
		out[3] = rx->options;
		break;
	}
	for (size_t i = 0; i < rx->len; i++)
		out[hdr + i] = rx->data[i];
	return hdr + rx->len;
}
