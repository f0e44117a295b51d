/*
 * drive_emu_frames.c - the drive_emu tests' shared drive and raw-frame
 * helpers (see drive_emu_frames.h).
 */
#include <string.h>

#include "tests/servod/drive_emu_frames.h"
#include "tests/testutil.h"

struct can_frame out[MAXF];
size_t nout;

static void capture(void *arg, const struct can_frame *f)
{
	(void)arg;
	if (nout < MAXF)
		out[nout++] = *f;
}

static const struct drive_emu_params params = {
	.node = NODE, .vel_lsb_rad_s = 0.01, .heartbeat_ms = 100, .tpdo_ms = 2
};

void fresh(struct drive_emu *d)
{
	nout = 0;
	drive_emu_init(d, &params, capture, NULL, 0);
}

void expect(size_t i, canid_t id, uint8_t len, const uint8_t *data)
{
	assert_true(i < nout);
	assert_int_equal(out[i].can_id, id);
	assert_int_equal(out[i].len, len);
	assert_memory_equal(out[i].data, data, len);
}

const uint8_t *sdo_raw(struct drive_emu *d, const uint8_t req[8])
{
	struct can_frame f = { .can_id = 0x600 + NODE, .len = 8 };
	memcpy(f.data, req, 8);
	size_t before = nout;
	drive_emu_rx(d, &f, 0);
	assert_int_equal(nout, before + 1);
	assert_int_equal(out[before].can_id, 0x580 + NODE);
	assert_int_equal(out[before].len, 8);
	return out[before].data;
}

uint32_t le32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

uint32_t dl(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size, uint32_t v)
{
	uint8_t q[8] = { (uint8_t)(0x23 | (4 - size) << 2), (uint8_t)index, (uint8_t)(index >> 8), sub,
			 (uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24) };
	const uint8_t *r = sdo_raw(d, q);
	assert_memory_equal(r + 1, q + 1, 3); /* index and sub echoed */
	if (r[0] == 0x80)
		return le32(r + 4);
	assert_int_equal(r[0], 0x60);
	assert_int_equal(le32(r + 4), 0);
	return 0;
}

uint32_t ul(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size, bool *aborted)
{
	uint8_t q[8] = { 0x40, (uint8_t)index, (uint8_t)(index >> 8), sub, 0, 0, 0, 0 };
	const uint8_t *r = sdo_raw(d, q);
	assert_memory_equal(r + 1, q + 1, 3);
	*aborted = r[0] == 0x80;
	if (!*aborted)
		assert_int_equal(r[0], 0x43 | (4 - size) << 2);
	return le32(r + 4);
}

uint32_t ul_ok(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size)
{
	bool a;
	uint32_t v = ul(d, index, sub, size, &a);
	assert_false(a);
	return v;
}

void nmt(struct drive_emu *d, uint8_t cmd, uint8_t node)
{
	struct can_frame f = { .can_id = 0, .len = 2, .data = { cmd, node } };
	drive_emu_rx(d, &f, 0);
}

void rpdo(struct drive_emu *d, uint16_t cw, int32_t vel, int64_t now)
{
	uint32_t v = (uint32_t)vel;
	struct can_frame f = { .can_id = 0x200 + NODE, .len = 6,
			       .data = { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)v, (uint8_t)(v >> 8),
					 (uint8_t)(v >> 16), (uint8_t)(v >> 24) } };
	drive_emu_rx(d, &f, now);
}
