/*
 * xbeed_link.c - bytes to xbee channel records (see xbeed_link.h).
 *
 * Invariant: l->rec always holds the last sample's values and the link's
 * own counters; sync_counters() copies the parser's in just before each
 * publication (a record never shows counters older than its moment) and at
 * the end of each feed (l->rec is current between calls).
 */
#include <math.h>
#include <string.h>

#include "drivers/xbee/downhole.h"
#include "drivers/xbee/xbee_rx.h"
#include "drivers/xbee/xbeed_link.h"

#define GAP_MAX 0x80000000u /* d >= 2^31: the counter went back, not forward */

static void sync_counters(struct xbeed_link *l)
{
	const struct xb_counters *c = &l->parser.c;
	l->rec.frames_ok = c->frames_ok;
	l->rec.checksum_errors = c->checksum_errors;
	l->rec.length_errors = c->length_errors;
	l->rec.bytes_discarded = c->bytes_discarded;
	l->rec.frames_aborted = c->aborted_frames;
	l->rec.escape_errors = c->escape_errors;
}

static void publish(struct xbeed_link *l, int64_t t_ns)
{
	sync_counters(l);
	l->rec.h = (struct bus_rec_head){ .t_ns = t_ns };
	l->state_said = true;
	if (l->publish)
		l->publish(l->arg, &l->rec);
}

static void count_gap(struct xbeed_link *l, uint32_t counter)
{
	if (l->have_counter) {
		uint32_t d = counter - l->rec.sample_counter; /* wraps with the counter */
		if (d > 1 && d < GAP_MAX)
			l->rec.samples_missed += d - 1;
	}
	l->have_counter = true;
}

/* The parser's callback: one good frame. */
static void on_frame(void *arg, const struct xb_frame *f)
{
	struct xbeed_link *l = arg;
	struct xb_rx rx;
	if (xb_rx_decode(f, &rx) != XB_RX_OK) { /* another type, or too short for its own */
		l->rec.unknown_frames++;
		return;
	}
	struct dh_sample s;
	if (dh_decode(rx.data, rx.len, &s) < 0) {
		l->rec.payload_errors++;
		return;
	}
	count_gap(l, s.counter);
	l->rec.omega2_rad_s = s.omega2_rad_s;
	l->rec.domega2_rad_s2 = s.domega2_rad_s2;
	l->rec.battery_v = s.battery_v;
	l->rec.sample_counter = s.counter;
	l->rec.rssi_dbm = rx.has_rssi ? rx.rssi_dbm : CH_RSSI_NONE;
	l->rec.sensor_status = s.status;
	l->rec.payload_version = s.version;
	l->rec.frame_type = f->api_id;
	l->rec.link_state = CH_XBEE_LINK_UP;
	l->since_ns = l->rx_ns;
	l->samples++;
	publish(l, l->rx_ns);
}

int xbeed_link_init(struct xbeed_link *l, int api_mode, int64_t now_ns, xbeed_publish_fn fn,
		    void *arg)
{
	memset(l, 0, sizeof *l);
	if (xb_parser_init(&l->parser, api_mode) < 0)
		return -1;
	l->publish = fn;
	l->arg = arg;
	l->since_ns = now_ns;
	l->rec.omega2_rad_s = NAN; /* no sample yet */
	l->rec.domega2_rad_s2 = NAN;
	l->rec.battery_v = NAN;
	l->rec.rssi_dbm = CH_RSSI_NONE;
	l->rec.link_state = CH_XBEE_LINK_NO_DATA;
	return 0;
}

size_t xbeed_link_feed(struct xbeed_link *l, const uint8_t *bytes, size_t n, int64_t rx_ns)
{
	uint64_t before = l->samples;
	l->rx_ns = rx_ns;
	xb_parser_feed(&l->parser, bytes, n, on_frame, l);
	sync_counters(l);
	return (size_t)(l->samples - before);
}

bool xbeed_link_check(struct xbeed_link *l, int64_t now_ns, int64_t no_data_ns)
{
	if (l->rec.link_state == CH_XBEE_LINK_DEVICE_LOST || now_ns - l->since_ns < no_data_ns)
		return false;
	if (l->rec.link_state == CH_XBEE_LINK_UP) {
		l->rec.link_state = CH_XBEE_LINK_NO_DATA;
		l->state_said = false;
	}
	if (l->state_said)
		return false;
	publish(l, now_ns);
	return true;
}

void xbeed_link_lost(struct xbeed_link *l, int64_t now_ns)
{
	l->rec.device_losses++;
	l->rec.link_state = CH_XBEE_LINK_DEVICE_LOST;
	l->have_counter = false; /* samples sent meanwhile are not a gap */
	publish(l, now_ns);
}

void xbeed_link_opened(struct xbeed_link *l, int64_t now_ns)
{
	if (l->rec.link_state != CH_XBEE_LINK_DEVICE_LOST)
		return;
	l->rec.link_state = CH_XBEE_LINK_NO_DATA;
	l->state_said = false;
	l->since_ns = now_ns;
}

uint32_t xbeed_link_state(const struct xbeed_link *l)
{
	return l->rec.link_state;
}
