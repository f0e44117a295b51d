/*
 * test_xbee_codec.c - the XBee codecs on Digi's published vectors and on
 * streams built to break them: every stream is fed whole, one byte at a
 * time and in random chunks, and must give the same frames and counters;
 * garbage, bad checksums, bad lengths, truncated frames and false
 * delimiters are counted and never cost a good frame that follows.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/xbee/downhole.h"
#include "drivers/xbee/xbee_frame.h"
#include "drivers/xbee/xbee_rx.h"
#include "tests/testutil.h"

#define MAXF 64

struct got {
	size_t n;
	struct xb_frame f[MAXF];
};

static void collect(void *arg, const struct xb_frame *f)
{
	struct got *g = arg;
	if (g->n < MAXF)
		g->f[g->n] = *f;
	g->n++;
}

/* Parses the stream three ways; asserts they agree; returns the whole-feed
 * result in *g and counters in *c. */
static void parse3(int mode, const uint8_t *s, size_t n, struct got *g, struct xb_counters *c)
{
	struct xb_parser p;
	struct got g1 = { 0 }, g2 = { 0 }, g3 = { 0 };
	assert_int_equal(xb_parser_init(&p, mode), 0);
	size_t delivered = xb_parser_feed(&p, s, n, collect, &g1);
	assert_int_equal(delivered, g1.n);
	struct xb_counters c1 = p.c;
	assert_int_equal(xb_parser_init(&p, mode), 0);
	for (size_t i = 0; i < n; i++)
		xb_parser_feed(&p, s + i, 1, collect, &g2);
	struct xb_counters c2 = p.c;
	assert_int_equal(xb_parser_init(&p, mode), 0);
	srand(7);
	for (size_t i = 0; i < n;) {
		size_t k = 1 + (size_t)rand() % 17;
		if (k > n - i)
			k = n - i;
		xb_parser_feed(&p, s + i, k, collect, &g3);
		i += k;
	}
	struct xb_counters c3 = p.c;
	assert_int_equal(g1.n, g2.n);
	assert_int_equal(g1.n, g3.n);
	for (size_t i = 0; i < g1.n && i < MAXF; i++) {
		assert_int_equal(g1.f[i].api_id, g2.f[i].api_id);
		assert_int_equal(g1.f[i].len, g2.f[i].len);
		assert_memory_equal(g1.f[i].data, g2.f[i].data, g1.f[i].len);
		assert_memory_equal(g1.f[i].data, g3.f[i].data, g1.f[i].len);
	}
	assert_memory_equal(&c1, &c2, sizeof c1);
	assert_memory_equal(&c1, &c3, sizeof c1);
	*g = g1;
	*c = c1;
}

static void test_digi_vectors(void **state)
{
	(void)state;
	/* Digi: TX request (0x01) "Hello", checksum 0xB8 */
	const uint8_t hello[] = { 0x7E, 0x00, 0x0A, 0x01, 0x01, 0x50, 0x01, 0x00,
				  0x48, 0x65, 0x6C, 0x6C, 0x6F, 0xB8 };
	struct got g;
	struct xb_counters c;
	parse3(1, hello, sizeof hello, &g, &c);
	assert_int_equal(g.n, 1);
	assert_int_equal(g.f[0].api_id, 0x01);
	assert_int_equal(g.f[0].len, 9);
	assert_memory_equal(g.f[0].data + 4, "Hello", 5);
	parse3(2, hello, sizeof hello, &g, &c); /* nothing to escape: same in mode 2 */
	assert_int_equal(g.n, 1);
	uint8_t enc[XB_MAX_WIRE];
	assert_int_equal(xb_frame_encode(1, 0x01, hello + 4, 9, enc, sizeof enc), sizeof hello);
	assert_memory_equal(enc, hello, sizeof hello);

	/* Digi: 7E 00 02 23 11 CB escaped as 7E 00 02 23 7D 31 CB */
	const uint8_t esc[] = { 0x7E, 0x00, 0x02, 0x23, 0x7D, 0x31, 0xCB };
	const uint8_t plain[] = { 0x7E, 0x00, 0x02, 0x23, 0x11, 0xCB };
	parse3(2, esc, sizeof esc, &g, &c);
	assert_int_equal(g.n, 1);
	assert_int_equal(g.f[0].api_id, 0x23);
	assert_int_equal(g.f[0].len, 1);
	assert_int_equal(g.f[0].data[0], 0x11);
	parse3(1, plain, sizeof plain, &g, &c);
	assert_int_equal(g.n, 1);
	assert_int_equal(xb_frame_encode(2, 0x23, (const uint8_t[]){ 0x11 }, 1, enc, sizeof enc),
			 sizeof esc);
	assert_memory_equal(enc, esc, sizeof esc);
	assert_int_equal(xb_frame_encode(1, 0x23, (const uint8_t[]){ 0x11 }, 1, enc, sizeof enc),
			 sizeof plain);
	assert_memory_equal(enc, plain, sizeof plain);
}

static void test_escapes_apply_to_length_and_checksum(void **state)
{
	(void)state;
	/* length 0x13 (19 bytes of frame data) must be escaped, and data
	 * chosen so that the checksum is 0x7E */
	uint8_t data[18];
	memset(data, 0x7D, sizeof data);
	unsigned sum = 0x90;
	for (size_t i = 0; i < sizeof data; i++)
		sum += data[i];
	data[17] = (uint8_t)(data[17] + (uint8_t)((0xFF - 0x7E) - (sum & 0xFF)));
	uint8_t enc[XB_MAX_WIRE];
	size_t n = xb_frame_encode(2, 0x90, data, sizeof data, enc, sizeof enc);
	assert_true(n > 0);
	assert_int_equal(enc[1], 0x00);
	assert_int_equal(enc[2], XB_ESC); /* length low byte 0x13 escaped */
	assert_int_equal(enc[3], 0x13 ^ 0x20);
	assert_int_equal(enc[n - 2], XB_ESC); /* checksum 0x7E escaped */
	assert_int_equal(enc[n - 1], 0x7E ^ 0x20);
	struct got g;
	struct xb_counters c;
	parse3(2, enc, n, &g, &c);
	assert_int_equal(g.n, 1);
	assert_memory_equal(g.f[0].data, data, sizeof data);
	assert_int_equal(c.frames_ok, 1);
	assert_int_equal(c.bytes_discarded, 0);
}

static size_t frame_of(int mode, uint8_t id, uint8_t fill, size_t len, uint8_t *out)
{
	uint8_t d[64];
	for (size_t i = 0; i < len; i++)
		d[i] = (uint8_t)(fill + i * 31); /* includes bytes that need escaping */
	return xb_frame_encode(mode, id, d, len, out, XB_MAX_WIRE);
}

static void test_errors_counted_and_good_frames_kept(void **state)
{
	(void)state;
	for (int mode = 1; mode <= 2; mode++) {
		uint8_t s[1024];
		size_t n = 0;
		const uint8_t garbage[] = { 0x00, 0x55, 0xAA, 0x13, 0x11, 0xFF }; /* no 0x7E */
		memcpy(s + n, garbage, sizeof garbage);
		n += sizeof garbage;
		n += frame_of(mode, 0x90, 1, 20, s + n);           /* good 1 */
		size_t bad = n;
		n += frame_of(mode, 0x90, 2, 20, s + n);
		s[n - 1] ^= 0x01;                                   /* bad checksum */
		if (mode == 2 && (s[n - 1] == 0x7E || s[n - 1] == 0x7D))
			s[n - 1] ^= 0x02;
		(void)bad;
		n += frame_of(mode, 0x91, 3, 30, s + n);           /* good 2 */
		const uint8_t zero_len[] = { 0x7E, 0x00, 0x00 };   /* length 0 */
		memcpy(s + n, zero_len, sizeof zero_len);
		n += sizeof zero_len;
		const uint8_t long_len[] = { 0x7E, 0x02, 0x00 };   /* 512 > XB_MAX_DATA */
		memcpy(s + n, long_len, sizeof long_len);
		n += sizeof long_len;
		n += frame_of(mode, 0x81, 4, 10, s + n);           /* good 3 */
		size_t trunc = frame_of(mode, 0x80, 5, 25, s + n); /* truncated: cut short */
		n += trunc / 2;
		n += frame_of(mode, 0x80, 6, 12, s + n);           /* good 4 */
		struct got g;
		struct xb_counters c;
		parse3(mode, s, n, &g, &c);
		printf("mode %d: %zu frames, checksum %llu, length %llu, aborted %llu, discarded %llu\n",
		       mode, g.n, (unsigned long long)c.checksum_errors,
		       (unsigned long long)c.length_errors, (unsigned long long)c.aborted_frames,
		       (unsigned long long)c.bytes_discarded);
		assert_int_equal(g.n, 4);
		assert_int_equal(g.f[0].api_id, 0x90);
		assert_int_equal(g.f[1].api_id, 0x91);
		assert_int_equal(g.f[2].api_id, 0x81);
		assert_int_equal(g.f[3].api_id, 0x80);
		assert_int_equal(g.f[3].data[0], 6);
		assert_true(c.checksum_errors >= 1);
		assert_true(c.length_errors >= 2);
		assert_true(c.bytes_discarded >= sizeof garbage);
		if (mode == 2)
			assert_int_equal(c.aborted_frames, 1); /* the truncated one */
	}
}

static void test_mode1_false_delimiter_rescanned(void **state)
{
	(void)state;
	/* a 0x7E in garbage whose "length" swallows a real frame: the real
	 * frame is found when the false one fails its checksum */
	uint8_t s[256];
	size_t n = 0;
	s[n++] = 0x7E;
	s[n++] = 0x00;
	s[n++] = 0x08; /* claims 8 bytes: takes the start of the real frame */
	n += frame_of(1, 0x90, 9, 16, s + n);
	struct got g;
	struct xb_counters c;
	parse3(1, s, n, &g, &c);
	assert_int_equal(g.n, 1);
	assert_int_equal(g.f[0].api_id, 0x90);
	assert_int_equal(g.f[0].len, 16);
	assert_int_equal(c.checksum_errors, 1);
}

static void test_rx_types(void **state)
{
	(void)state;
	struct xb_frame f = { .api_id = XB_RX_64 };
	const uint8_t rx64[] = { 0, 0x13, 0xA2, 0, 0x40, 0x52, 0x2B, 0xAA, 0x28, 0x00, 'h', 'i' };
	memcpy(f.data, rx64, sizeof rx64);
	f.len = sizeof rx64;
	struct xb_rx rx;
	assert_int_equal(xb_rx_decode(&f, &rx), XB_RX_OK);
	assert_true(rx.src64 == 0x0013A20040522BAAull);
	assert_true(rx.has_rssi);
	assert_int_equal(rx.rssi_dbm, -40);
	assert_int_equal(rx.len, 2);
	assert_memory_equal(rx.data, "hi", 2);

	f.api_id = XB_RX_16;
	const uint8_t rx16[] = { 0x12, 0x34, 0x50, 0x01, 'x' };
	memcpy(f.data, rx16, sizeof rx16);
	f.len = sizeof rx16;
	assert_int_equal(xb_rx_decode(&f, &rx), XB_RX_OK);
	assert_int_equal(rx.src16, 0x1234);
	assert_int_equal(rx.rssi_dbm, -80);
	assert_int_equal(rx.options, 1);
	assert_int_equal(rx.len, 1);

	f.api_id = XB_RX_ZIGBEE;
	memset(f.data, 0, 11);
	f.data[8] = 0xFF;
	f.data[9] = 0xFE;
	f.data[10] = 0x01;
	f.data[11] = 'z';
	f.len = 12;
	assert_int_equal(xb_rx_decode(&f, &rx), XB_RX_OK);
	assert_false(rx.has_rssi);
	assert_int_equal(rx.src16, 0xFFFE);
	assert_int_equal(rx.len, 1);
	f.len = 10;
	assert_int_equal(xb_rx_decode(&f, &rx), XB_RX_TOO_SHORT);

	f.api_id = XB_RX_EXPLICIT;
	f.len = 17;
	assert_int_equal(xb_rx_decode(&f, &rx), XB_RX_OK);
	assert_int_equal(rx.len, 0);
	f.len = 16;
	assert_int_equal(xb_rx_decode(&f, &rx), XB_RX_TOO_SHORT);
	f.api_id = 0x8B;
	assert_int_equal(xb_rx_decode(&f, &rx), XB_RX_UNKNOWN_TYPE);
}

static void test_downhole_payload(void **state)
{
	(void)state;
	struct dh_sample in = { .status = DH_STATUS_GYRO_OK,
				.counter = 0xDEADBEEF,
				.omega2_rad_s = 10.4719,
				.domega2_rad_s2 = -33.37,
				.battery_v = 3.712 },
			 out;
	uint8_t b[DH_PAYLOAD_BYTES];
	dh_encode(&in, b);
	assert_int_equal(dh_decode(b, sizeof b, &out), 0);
	assert_int_equal(out.counter, 0xDEADBEEF);
	assert_int_equal(out.status, DH_STATUS_GYRO_OK);
	assert_true(fabs(out.omega2_rad_s - in.omega2_rad_s) <= DH_OMEGA2_LSB / 2);
	assert_true(fabs(out.domega2_rad_s2 - in.domega2_rad_s2) <= DH_DOMEGA2_LSB / 2);
	assert_true(fabs(out.battery_v - 3.712) < 1e-9);
	in.omega2_rad_s = 1000; /* beyond +-327 rad/s */
	dh_encode(&in, b);
	assert_int_equal(dh_decode(b, sizeof b, &out), 0);
	assert_true(out.status & DH_STATUS_CLIPPED);
	assert_true(fabs(out.omega2_rad_s - 327.67) < 1e-9);
	assert_int_equal(dh_decode(b, sizeof b - 1, &out), -1);
	b[0] = 2;
	assert_int_equal(dh_decode(b, sizeof b, &out), -1);
}

static void test_random_streams_never_break_the_parser(void **state)
{
	(void)state;
	uint8_t s[4096];
	srand(12345);
	for (int round = 0; round < 200; round++) {
		for (size_t i = 0; i < sizeof s; i++)
			s[i] = (uint8_t)(rand() % 4 == 0 ? 0x7E : rand());
		for (int mode = 1; mode <= 2; mode++) {
			struct got g;
			struct xb_counters c;
			parse3(mode, s, sizeof s, &g, &c);
		}
	}
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_digi_vectors),
		cmocka_unit_test(test_escapes_apply_to_length_and_checksum),
		cmocka_unit_test(test_errors_counted_and_good_frames_kept),
		cmocka_unit_test(test_mode1_false_delimiter_rescanned),
		cmocka_unit_test(test_rx_types),
		cmocka_unit_test(test_downhole_payload),
		cmocka_unit_test(test_random_streams_never_break_the_parser),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
