/*
 * downhole.h - the down-hole sensor's payload, the RF data of its XBee
 * frames: defined once here for the decoder (xbeed) and the emulator
 * (rigsim). Little-endian, 12 bytes:
 *
 *   off size field
 *   0   1    version          DH_VERSION
 *   1   1    status           DH_STATUS_* bits
 *   2   4    sample counter   u32, +1 per sample, wraps
 *   6   2    omega2           s16, DH_OMEGA2_LSB rad/s per count
 *   8   2    domega2          s16, DH_DOMEGA2_LSB rad/s^2 per count
 *   10  2    battery          u16, mV
 *
 * Invariants: encode then decode is exact up to the stated LSBs; values
 * beyond the int16 range are clamped by the encoder and flagged
 * (DH_STATUS_CLIPPED); the decoder refuses another length or version.
 */
#ifndef RTRIG_DRIVERS_XBEE_DOWNHOLE_H
#define RTRIG_DRIVERS_XBEE_DOWNHOLE_H

#include <stddef.h>
#include <stdint.h>

#define DH_VERSION 1
#define DH_PAYLOAD_BYTES 12
#define DH_OMEGA2_LSB 0.01   /* rad/s: +-327 rad/s (3100 RPM) */
#define DH_DOMEGA2_LSB 0.1   /* rad/s^2: +-3276 rad/s^2 */

enum {
	DH_STATUS_GYRO_OK = 1u << 0,
	DH_STATUS_LOW_BATTERY = 1u << 1,
	DH_STATUS_CLIPPED = 1u << 2, /* a value was beyond its field's range */
};

struct dh_sample {
	uint8_t version;
	uint8_t status;
	uint32_t counter;
	double omega2_rad_s;
	double domega2_rad_s2;
	double battery_v;
};

/* Writes DH_PAYLOAD_BYTES bytes. */
void dh_encode(const struct dh_sample *s, uint8_t out[DH_PAYLOAD_BYTES]);

/* 0, or -1 when len or version is wrong. */
int dh_decode(const uint8_t *in, size_t len, struct dh_sample *s);

#endif
