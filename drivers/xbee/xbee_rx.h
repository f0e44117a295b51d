/*
 * xbee_rx.h - the receive frame types a down-hole sensor's data arrives in:
 * 0x90 (ZigBee receive packet), 0x91 (explicit receive indicator), 0x80 (RX
 * packet, 64-bit source; carries RSSI) and 0x81 (RX packet, 16-bit source;
 * carries RSSI). Pure: a parsed frame in, source, RSSI and RF data out.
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

#endif
