/*
 * downhole.c - the down-hole payload codec (see downhole.h).
 */
#include <math.h>

#include "drivers/xbee/downhole.h"

static int16_t to_s16(double v, double lsb, uint8_t *status)
{
	double c = nearbyint(v / lsb);
	if (!(c >= INT16_MIN)) { /* also NaN */
		*status |= DH_STATUS_CLIPPED;
		return isnan(c) ? 0 : INT16_MIN;
	}
	if (c > INT16_MAX) {
		*status |= DH_STATUS_CLIPPED;
		return INT16_MAX;
	}
	return (int16_t)c;
}

static void put16(uint8_t *p, uint16_t v)
{
	p[0] = (uint8_t)v;
	p[1] = (uint8_t)(v >> 8);
}

static uint16_t get16(const uint8_t *p)
{
	return (uint16_t)(p[0] | (p[1] << 8));
}

void dh_encode(const struct dh_sample *s, uint8_t out[DH_PAYLOAD_BYTES])
{
	uint8_t status = s->status;
	int16_t w = to_s16(s->omega2_rad_s, DH_OMEGA2_LSB, &status);
	int16_t dw = to_s16(s->domega2_rad_s2, DH_DOMEGA2_LSB, &status);
	double mv = nearbyint(s->battery_v * 1000.0);
	uint16_t bat = mv <= 0 || isnan(mv) ? 0 : mv >= 65535 ? 65535 : (uint16_t)mv;
	out[0] = DH_VERSION;
	out[1] = status;
	out[2] = (uint8_t)s->counter;
	out[3] = (uint8_t)(s->counter >> 8);
	out[4] = (uint8_t)(s->counter >> 16);
	out[5] = (uint8_t)(s->counter >> 24);
	put16(out + 6, (uint16_t)w);
	put16(out + 8, (uint16_t)dw);
	put16(out + 10, bat);
}

int dh_decode(const uint8_t *in, size_t len, struct dh_sample *s)
{
	if (len != DH_PAYLOAD_BYTES || in[0] != DH_VERSION)
		return -1;
	s->version = in[0];
	s->status = in[1];
	s->counter = (uint32_t)in[2] | (uint32_t)in[3] << 8 | (uint32_t)in[4] << 16 |
		     (uint32_t)in[5] << 24;
	s->omega2_rad_s = (int16_t)get16(in + 6) * DH_OMEGA2_LSB;
	s->domega2_rad_s2 = (int16_t)get16(in + 8) * DH_DOMEGA2_LSB;
	s->battery_v = get16(in + 10) / 1000.0;
	return 0;
}
