/*
 * xbee_rx.h - the receive frame types a down-hole sensor's data arrives in:
 * 0x90 (ZigBee receive packet), 0x91 (explicit receive indicator), 0x80 (RX
 * packet, 64-bit source; carries RSSI) and 0x81 (RX packet, 16-bit source;
 * carries RSSI). Pure: a parsed frame in, source, RSSI and RF data out; and
 * the inverse, for the emulated sensor (rigsim) and the tests.
 *
 * Invariant: xb_rx_decode(frame of xb_rx_encode(rx)) gives rx back (RSSI
 * only for 0x80 and 0x81, endpoints, cluster and profile of 0x91 fixed).
 */
#ifndef RTRIG_DRIVERS_XBEE_RX_H
#define RTRIG_DRIVERS_XBEE_RX_H

#include <stdbool.h>
#include <stdint.h>

#include "drivers/xbee/xbee_frame.h"

#define XB_RX_ZIGBEE 0x90
#define XB_RX_EXPLICIT 0x91
#define XB_RX_64 0x80
#define XB_RX_16 0x81

struct xb_rx {
	uint8_t api_id;
	uint64_t src64;      /* 0 when the frame has only a 16-bit address */
	uint16_t src16;      /* 0xFFFE when unknown or absent */
	bool has_rssi;
	int rssi_dbm;        /* e.g. -40 */
	uint8_t options;
	const uint8_t *data; /* RF data, inside the frame */
	uint16_t len;
};

enum xb_rx_result { XB_RX_OK, XB_RX_UNKNOWN_TYPE, XB_RX_TOO_SHORT };

enum xb_rx_result xb_rx_decode(const struct xb_frame *f, struct xb_rx *rx);

/*
 * The frame data after the API identifier for rx (its api_id, addresses,
 * RSSI for 0x80/0x81 as -rssi_dbm in 0..255, options, rx->data of rx->len
 * bytes) into out. Returns the bytes written, or 0 for another frame type
 * or when cap is too small.
 */
size_t xb_rx_encode(const struct xb_rx *rx, uint8_t *out, size_t cap);

#endif
