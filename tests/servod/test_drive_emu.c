/*
 * test_drive_emu.c - the emulated CiA 402 drive on byte-exact frames: the
 * boot-up, SDO upload and download of every object and each abort with
 * its code, the PDO mapping rules, PDOs only in NMT operational, the 402
 * transitions through RPDO1, a fault with its EMCY and the reset on a
 * rising edge only, heartbeat and TPDO timing, the silent hook, the speed
 * demand's ramp, reset node restoring the defaults, foreign frames counted.
 */
#include <linux/can/error.h>
#include <math.h>
#include <string.h>

#include "drivers/servo/drive_emu.h"
#include "tests/testutil.h"

#define MS 1000000LL
#define NODE 5
#define MAXF 4096

static struct can_frame out[MAXF];
static size_t nout;

static void capture(void *arg, const struct can_frame *f)
{
	(void)arg;
	if (nout < MAXF)
		out[nout++] = *f;
}

static const struct drive_emu_params params = {
	.node = NODE, .vel_lsb_rad_s = 0.01, .heartbeat_ms = 100, .tpdo_ms = 2
};

static void fresh(struct drive_emu *d)
{
	nout = 0;
	drive_emu_init(d, &params, capture, NULL, 0);
}

static void expect(size_t i, canid_t id, uint8_t len, const uint8_t *data)
{
	assert_true(i < nout);
	assert_int_equal(out[i].can_id, id);
	assert_int_equal(out[i].len, len);
	assert_memory_equal(out[i].data, data, len);
}

/* Sends raw SDO bytes to the drive and returns the 8 response bytes. */
static const uint8_t *sdo_raw(struct drive_emu *d, const uint8_t req[8])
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

static uint32_t le32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Download of size bytes: 0, or the abort code. */
static uint32_t dl(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size, uint32_t v)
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

/* Upload: the value (size bytes expected), or the abort code with *aborted. */
static uint32_t ul(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size, bool *aborted)
{
	uint8_t q[8] = { 0x40, (uint8_t)index, (uint8_t)(index >> 8), sub, 0, 0, 0, 0 };
	const uint8_t *r = sdo_raw(d, q);
	assert_memory_equal(r + 1, q + 1, 3);
	*aborted = r[0] == 0x80;
	if (!*aborted)
		assert_int_equal(r[0], 0x43 | (4 - size) << 2);
	return le32(r + 4);
}

static uint32_t ul_ok(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size)
{
	bool a;
	uint32_t v = ul(d, index, sub, size, &a);
	assert_false(a);
	return v;
}

static void nmt(struct drive_emu *d, uint8_t cmd, uint8_t node)
{
	struct can_frame f = { .can_id = 0, .len = 2, .data = { cmd, node } };
	drive_emu_rx(d, &f, 0);
}

static void rpdo(struct drive_emu *d, uint16_t cw, int32_t vel, int64_t now)
{
	uint32_t v = (uint32_t)vel;
	struct can_frame f = { .can_id = 0x200 + NODE, .len = 6,
			       .data = { (uint8_t)cw, (uint8_t)(cw >> 8), (uint8_t)v, (uint8_t)(v >> 8),
					 (uint8_t)(v >> 16), (uint8_t)(v >> 24) } };
	drive_emu_rx(d, &f, now);
}

static void test_boot_up_and_heartbeat(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	assert_int_equal(nout, 1);
	expect(0, 0x700 + NODE, 1, (const uint8_t[]){ 0x00 });
	assert_int_equal(d.nmt, CO_STATE_PREOP);
	assert_int_equal(d.state, CIA402_SWITCH_ON_DISABLED);
	/* heartbeats every 100 ms (state pre-operational 0x7F), none between */
	for (int64_t t = 1; t <= 1000; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(nout, 11);
	for (size_t i = 1; i < nout; i++)
		expect(i, 0x700 + NODE, 1, (const uint8_t[]){ 0x7F });
	assert_int_equal(d.n.heartbeats, 11);
	assert_int_equal(d.n.tpdos, 0); /* no TPDO outside operational */
	/* 0x1017 = 0: no heartbeat at all */
	assert_int_equal(dl(&d, 0x1017, 0, 2, 0), 0);
	nout = 0;
	for (int64_t t = 1001; t <= 2000; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(nout, 0);
}

static void test_sdo_every_object(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	/* byte-exact: upload of the device type */
	const uint8_t *r = sdo_raw(&d, (const uint8_t[]){ 0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0 });
	assert_memory_equal(r, ((const uint8_t[]){ 0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00 }), 8);
	/* byte-exact: download of 0x1017 = 200 ms (2 bytes) and its confirmation */
	r = sdo_raw(&d, (const uint8_t[]){ 0x2B, 0x17, 0x10, 0x00, 0xC8, 0x00, 0, 0 });
	assert_memory_equal(r, ((const uint8_t[]){ 0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0 }), 8);
	assert_int_equal(d.heartbeat_ms, 200);
	assert_int_equal(ul_ok(&d, 0x1017, 0, 2), 200);
	assert_int_equal(ul_ok(&d, 0x1001, 0, 1), 0);
	assert_int_equal(ul_ok(&d, 0x1400, 0, 1), 1);
	assert_int_equal(ul_ok(&d, 0x1400, 1, 4), 0x200 + NODE);
	assert_int_equal(ul_ok(&d, 0x1800, 0, 1), 5);
	assert_int_equal(ul_ok(&d, 0x1800, 1, 4), 0x180 + NODE);
	assert_int_equal(ul_ok(&d, 0x1800, 2, 1), 255);
	assert_int_equal(ul_ok(&d, 0x1800, 5, 2), 2);
	assert_int_equal(ul_ok(&d, 0x1600, 0, 1), 2);
	assert_int_equal(ul_ok(&d, 0x1600, 1, 4), 0x60400010);
	assert_int_equal(ul_ok(&d, 0x1600, 2, 4), 0x60FF0020);
	assert_int_equal(ul_ok(&d, 0x1A00, 0, 1), 2);
	assert_int_equal(ul_ok(&d, 0x1A00, 1, 4), 0x60410010);
	assert_int_equal(ul_ok(&d, 0x1A00, 2, 4), 0x606C0020);
	assert_int_equal(ul_ok(&d, 0x603F, 0, 2), 0);
	assert_int_equal(ul_ok(&d, 0x6040, 0, 2), 0);
	assert_int_equal(ul_ok(&d, 0x6041, 0, 2), 0x0240);
	assert_int_equal(ul_ok(&d, 0x6060, 0, 1), 0);
	assert_int_equal(ul_ok(&d, 0x6061, 0, 1), 0);
	assert_int_equal(ul_ok(&d, 0x606C, 0, 4), 0);
	assert_int_equal(ul_ok(&d, 0x60FF, 0, 4), 0);
	assert_int_equal(ul_ok(&d, 0x6083, 0, 4), 0);
	assert_int_equal(ul_ok(&d, 0x6084, 0, 4), 0);
	/* downloads of every writable object */
	assert_int_equal(dl(&d, 0x6060, 0, 1, 3), 0);
	assert_int_equal(ul_ok(&d, 0x6061, 0, 1), 3);
	assert_int_equal(dl(&d, 0x60FF, 0, 4, (uint32_t)-1234), 0);
	assert_int_equal((int32_t)ul_ok(&d, 0x60FF, 0, 4), -1234);
	assert_int_equal(dl(&d, 0x6083, 0, 4, 5000), 0);
	assert_int_equal(dl(&d, 0x6084, 0, 4, 6000), 0);
	assert_int_equal(ul_ok(&d, 0x6083, 0, 4), 5000);
	assert_int_equal(ul_ok(&d, 0x6084, 0, 4), 6000);
	assert_int_equal(dl(&d, 0x1800, 2, 1, 254), 0);
	assert_int_equal(dl(&d, 0x1800, 5, 2, 10), 0);
	assert_int_equal(dl(&d, 0x6040, 0, 2, 0x0006), 0);
	assert_int_equal(d.state, CIA402_READY);
	assert_int_equal(ul_ok(&d, 0x6041, 0, 2), 0x0231);
	/* aborts, byte-exact for one */
	r = sdo_raw(&d, (const uint8_t[]){ 0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0 });
	assert_memory_equal(r, ((const uint8_t[]){ 0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06 }), 8);
	bool a;
	assert_int_equal(ul(&d, 0x1017, 1, 2, &a), CO_ABORT_NO_SUB);
	assert_true(a);
	assert_int_equal(ul(&d, 0x1800, 3, 2, &a), CO_ABORT_NO_SUB);
	assert_int_equal(ul(&d, 0x1600, 9, 4, &a), CO_ABORT_NO_SUB);
	assert_int_equal(dl(&d, 0x1000, 0, 4, 1), CO_ABORT_READ_ONLY);
	assert_int_equal(dl(&d, 0x6041, 0, 2, 1), CO_ABORT_READ_ONLY);
	assert_int_equal(dl(&d, 0x606C, 0, 4, 1), CO_ABORT_READ_ONLY);
	assert_int_equal(dl(&d, 0x1400, 0, 1, 1), CO_ABORT_READ_ONLY);
	assert_int_equal(dl(&d, 0x1017, 0, 4, 100), CO_ABORT_LENGTH);
	assert_int_equal(dl(&d, 0x6040, 0, 1, 6), CO_ABORT_LENGTH);
	assert_int_equal(dl(&d, 0x6060, 0, 1, 1), CO_ABORT_RANGE);
	assert_int_equal(dl(&d, 0x1800, 2, 1, 1), CO_ABORT_RANGE); /* SYNC: not here */
	assert_int_equal(dl(&d, 0x1400, 1, 4, 0x20000201), CO_ABORT_RANGE); /* extended id */
	assert_int_equal(dl(&d, 0x1400, 1, 4, 0x301), CO_ABORT_RANGE); /* valid: id fixed */
	assert_int_equal(dl(&d, 0x2000, 0, 4, 1), CO_ABORT_NO_OBJECT);
	/* a segmented download (e = 0) and an unknown specifier */
	r = sdo_raw(&d, (const uint8_t[]){ 0x21, 0x17, 0x10, 0x00, 8, 0, 0, 0 });
	assert_memory_equal(r, ((const uint8_t[]){ 0x80, 0x17, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05 }), 8);
	r = sdo_raw(&d, (const uint8_t[]){ 0xC0, 0x17, 0x10, 0x00, 0, 0, 0, 0 });
	assert_int_equal(le32(r + 4), CO_ABORT_BAD_COMMAND);
	assert_int_equal(d.n.sdo_aborts, 17);
	/* a client's abort is not answered; a short frame is not an SDO */
	size_t before = nout;
	struct can_frame f = { .can_id = 0x600 + NODE, .len = 8, .data = { 0x80, 0x17, 0x10 } };
	drive_emu_rx(&d, &f, 0);
	f.len = 4;
	uint64_t ign = d.n.ignored;
	drive_emu_rx(&d, &f, 0);
	assert_int_equal(nout, before);
	assert_int_equal(d.n.ignored, ign + 1);
}

static void test_mapping_rules(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	/* while valid: no change to the mapping at all */
	assert_int_equal(dl(&d, 0x1600, 1, 4, 0x60400010), CO_ABORT_STATE);
	assert_int_equal(dl(&d, 0x1600, 0, 1, 0), CO_ABORT_STATE);
	assert_int_equal(dl(&d, 0x1400, 1, 4, 0x80000200 + NODE), 0);
	/* not valid, count 2: entries still locked */
	assert_int_equal(dl(&d, 0x1600, 1, 4, 0x60400010), CO_ABORT_STATE);
	assert_int_equal(dl(&d, 0x1600, 0, 1, 0), 0);
	/* what cannot be mapped into the RPDO */
	assert_int_equal(dl(&d, 0x1600, 1, 4, 0x60410010), CO_ABORT_PDO_MAPPING); /* read-only */
	assert_int_equal(dl(&d, 0x1600, 1, 4, 0x60FF0010), CO_ABORT_PDO_MAPPING); /* 16 of 32 bits */
	assert_int_equal(dl(&d, 0x1600, 1, 4, 0x10170010), CO_ABORT_PDO_MAPPING); /* not mappable */
	assert_int_equal(dl(&d, 0x1600, 1, 4, 0x20000020), CO_ABORT_PDO_MAPPING); /* no object */
	assert_int_equal(dl(&d, 0x1600, 1, 2, 0x0010), CO_ABORT_LENGTH);
	/* a new mapping: target velocity first, then the controlword */
	assert_int_equal(dl(&d, 0x1600, 1, 4, 0x60FF0020), 0);
	assert_int_equal(dl(&d, 0x1600, 2, 4, 0x60400010), 0);
	assert_int_equal(dl(&d, 0x1600, 0, 1, 9), CO_ABORT_PDO_MAPPING);
	assert_int_equal(dl(&d, 0x1600, 0, 1, 3), CO_ABORT_PDO_MAPPING); /* entry 3 is empty */
	assert_int_equal(dl(&d, 0x1600, 0, 1, 2), 0);
	assert_int_equal(dl(&d, 0x1400, 1, 4, 0x200 + NODE), 0);
	assert_int_equal(ul_ok(&d, 0x1600, 1, 4), 0x60FF0020);
	/* it is used: in operational the RPDO is (velocity, controlword) */
	nmt(&d, CO_NMT_START, NODE);
	struct can_frame f = { .can_id = 0x200 + NODE, .len = 6, .data = { 0x10, 0x27, 0, 0, 0x06, 0 } };
	drive_emu_rx(&d, &f, 0);
	assert_int_equal(d.target_vel, 10000);
	assert_int_equal(d.state, CIA402_READY);
	/* TPDO: more than 64 bits is refused; the TPDO accepts read-only objects */
	assert_int_equal(dl(&d, 0x1800, 1, 4, 0x80000180 + NODE), 0);
	assert_int_equal(dl(&d, 0x1A00, 0, 1, 0), 0);
	for (uint8_t s = 1; s <= 3; s++)
		assert_int_equal(dl(&d, 0x1A00, s, 4, 0x606C0020), 0);
	assert_int_equal(dl(&d, 0x1A00, 0, 1, 3), CO_ABORT_PDO_MAPPING);
	assert_int_equal(dl(&d, 0x1A00, 1, 4, 0x603F0010), 0);
	assert_int_equal(dl(&d, 0x1A00, 2, 4, 0x60610008), 0);
	assert_int_equal(dl(&d, 0x1A00, 0, 1, 2), 0);
	assert_int_equal(dl(&d, 0x1800, 1, 4, 0x180 + NODE), 0);
	nout = 0;
	drive_emu_fault(&d, 0x3210, 0);
	drive_emu_tick(&d, 2 * MS, 0);
	assert_int_equal(nout, 2); /* EMCY, TPDO */
	expect(1, 0x180 + NODE, 3, (const uint8_t[]){ 0x10, 0x32, 0x00 });
}

static void test_pdos_only_in_operational(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	rpdo(&d, 0x0006, 0, 0);
	assert_int_equal(d.n.rpdos_ignored, 1);
	assert_int_equal(d.state, CIA402_SWITCH_ON_DISABLED);
	nout = 0;
	for (int64_t t = 1; t <= 10; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(nout, 0);
	nmt(&d, CO_NMT_START, 0); /* to all nodes */
	assert_int_equal(d.nmt, CO_STATE_OPERATIONAL);
	for (int64_t t = 11; t <= 20; t++)
		drive_emu_tick(&d, t * MS, 1.0);
	/* every 2 ms from the start: statusword 0x0240, velocity actual 100 units */
	assert_int_equal(nout, 5);
	for (size_t i = 0; i < nout; i++)
		expect(i, 0x180 + NODE, 6, (const uint8_t[]){ 0x40, 0x02, 100, 0, 0, 0 });
	rpdo(&d, 0x0006, 0, 20 * MS);
	assert_int_equal(d.n.rpdos, 1);
	assert_int_equal(d.state, CIA402_READY);
	/* a short RPDO is not applied */
	struct can_frame f = { .can_id = 0x200 + NODE, .len = 2, .data = { 0x07, 0 } };
	drive_emu_rx(&d, &f, 0);
	assert_int_equal(d.n.rpdos_ignored, 2);
	assert_int_equal(d.state, CIA402_READY);
	/* stopped: no PDOs, no SDO, heartbeat 0x04 */
	nmt(&d, CO_NMT_STOP, NODE);
	nout = 0;
	rpdo(&d, 0x0007, 0, 0);
	uint8_t q[8] = { 0x40, 0x41, 0x60, 0x00 };
	f = (struct can_frame){ .can_id = 0x600 + NODE, .len = 8 };
	memcpy(f.data, q, 8);
	drive_emu_rx(&d, &f, 0);
	for (int64_t t = 21; t <= 120; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(nout, 1);
	expect(0, 0x700 + NODE, 1, (const uint8_t[]){ 0x04 });
	assert_int_equal(d.state, CIA402_READY);
	/* pre-operational again, and a TPDO made not valid is not sent */
	nmt(&d, CO_NMT_PREOP, NODE);
	assert_int_equal(d.nmt, CO_STATE_PREOP);
	assert_int_equal(dl(&d, 0x1800, 1, 4, 0x80000180 + NODE), 0);
	nmt(&d, CO_NMT_START, NODE);
	nout = 0;
	for (int64_t t = 121; t <= 150; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(nout, 0);
	assert_int_equal(d.n.nmt_commands, 4);
}

static void test_402_transitions(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	nmt(&d, CO_NMT_START, NODE);
	static const struct { uint16_t cw; uint16_t sw; } steps[] = {
		{ 0x0006, 0x0231 }, { 0x0007, 0x0233 }, { 0x000F, 0x0237 }, /* 2, 3, 4 */
		{ 0x0007, 0x0233 }, { 0x000F, 0x0237 },                     /* 5, 4 */
		{ 0x0002, 0x0217 }, { 0x000F, 0x0237 },                     /* 11, 16 */
		{ 0x0006, 0x0231 }, { 0x0000, 0x0240 },                     /* 8, 7 */
		{ 0x000F, 0x0240 },                                         /* no jump */
	};
	for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
		rpdo(&d, steps[i].cw, 0, 0);
		assert_int_equal(ul_ok(&d, 0x6041, 0, 2), steps[i].sw);
		assert_int_equal(ul_ok(&d, 0x6040, 0, 2), steps[i].cw);
	}
}

static void test_fault_emcy_and_reset(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	nmt(&d, CO_NMT_START, NODE);
	assert_int_equal(dl(&d, 0x6060, 0, 1, 3), 0);
	rpdo(&d, 0x0006, 0, 0);
	rpdo(&d, 0x000F, 500, 0);
	drive_emu_tick(&d, 1 * MS, 0);
	assert_true(drive_emu_speed_cmd(&d) == 5.0);
	nout = 0;
	drive_emu_fault(&d, 0x2310, 2 * MS);
	assert_int_equal(nout, 1);
	expect(0, 0x080 + NODE, 8, (const uint8_t[]){ 0x10, 0x23, 0x01, 0, 0, 0, 0, 0 });
	assert_int_equal(ul_ok(&d, 0x6041, 0, 2), 0x0208);
	assert_int_equal(ul_ok(&d, 0x603F, 0, 2), 0x2310);
	assert_int_equal(ul_ok(&d, 0x1001, 0, 1), 0x01);
	assert_true(drive_emu_speed_cmd(&d) == 0.0);
	/* enable with bit 7 clear does nothing; bit 7 rising resets once */
	rpdo(&d, 0x000F, 500, 0);
	assert_int_equal(d.state, CIA402_FAULT);
	nout = 0;
	rpdo(&d, 0x0080, 0, 0);
	assert_int_equal(d.state, CIA402_SWITCH_ON_DISABLED);
	assert_int_equal(nout, 1);
	expect(0, 0x080 + NODE, 8, (const uint8_t[]){ 0, 0, 0, 0, 0, 0, 0, 0 });
	assert_int_equal(ul_ok(&d, 0x603F, 0, 2), 0);
	assert_int_equal(d.n.fault_resets, 1);
	/* a second fault: bit 7 held high is no edge */
	drive_emu_fault(&d, 0x4310, 0);
	rpdo(&d, 0x0080, 0, 0);
	assert_int_equal(d.state, CIA402_FAULT);
	rpdo(&d, 0x0000, 0, 0);
	rpdo(&d, 0x0080, 0, 0);
	assert_int_equal(d.state, CIA402_SWITCH_ON_DISABLED);
	assert_int_equal(d.n.emcys, 4);
	assert_int_equal(d.n.fault_resets, 2);
}

/* The drive running at 5 rad/s, watching master node 0x7F for 100 ms. */
static void enabled_watching(struct drive_emu *d, int16_t abort_option)
{
	fresh(d);
	nmt(d, CO_NMT_START, NODE);
	assert_int_equal(dl(d, 0x6060, 0, 1, 3), 0);
	assert_int_equal(ul_ok(d, 0x6007, 0, 2), 1); /* the default reaction: fault */
	assert_int_equal(dl(d, 0x6007, 0, 2, (uint16_t)abort_option), 0);
	assert_int_equal(ul_ok(d, 0x1016, 0, 1), 1);
	assert_int_equal(ul_ok(d, 0x1016, 1, 4), 0); /* off until configured */
	assert_int_equal(dl(d, 0x1016, 1, 4, 0x7F << 16 | 100), 0);
	rpdo(d, 0x0006, 0, 0);
	rpdo(d, 0x000F, 500, 0);
	drive_emu_tick(d, 1 * MS, 0);
	assert_true(drive_emu_speed_cmd(d) == 5.0);
}

static void master_heartbeat(struct drive_emu *d, int64_t now)
{
	struct can_frame f = { .can_id = 0x700 + 0x7F, .len = 1, .data = { 0x05 } };
	drive_emu_rx(d, &f, now);
}

/* CiA 301 heartbeat consumer (0x1016.1) with the CiA 402 reaction (0x6007):
 * monitoring starts with the master's first heartbeat; silent past the
 * time, the drive sends EMCY 0x8130 and faults (1), disables (2) or quick
 * stops (3) with the demand at 0, or only reports it (0). */
static void test_master_heartbeat_consumer(void **state)
{
	(void)state;
	struct drive_emu d;
	enabled_watching(&d, 1);
	/* bad consumer entries: node 0, the drive's own node, reserved bits */
	assert_int_equal(dl(&d, 0x1016, 1, 4, 0 << 16 | 100), CO_ABORT_RANGE);
	assert_int_equal(dl(&d, 0x1016, 1, 4, NODE << 16 | 100), CO_ABORT_RANGE);
	assert_int_equal(dl(&d, 0x1016, 1, 4, 0x01000000u | 0x7F << 16 | 100), CO_ABORT_RANGE);
	assert_int_equal(dl(&d, 0x6007, 0, 2, 4), CO_ABORT_RANGE);
	/* no heartbeat seen yet: not monitoring, however long */
	drive_emu_tick(&d, 5000 * MS, 0);
	assert_int_equal(d.state, CIA402_OPERATION_ENABLED);
	assert_int_equal(d.n.master_losses, 0);
	/* heartbeats within the time keep it running */
	for (int64_t t = 5000; t <= 6000; t += 50) {
		master_heartbeat(&d, t * MS);
		drive_emu_tick(&d, (t + 49) * MS, 0);
	}
	assert_int_equal(d.state, CIA402_OPERATION_ENABLED);
	assert_int_equal(d.n.master_heartbeats, 21);
	/* silent: at 100 ms still running, past it faulted with EMCY 0x8130 */
	drive_emu_tick(&d, 6100 * MS, 0);
	assert_int_equal(d.state, CIA402_OPERATION_ENABLED);
	nout = 0;
	drive_emu_tick(&d, 6101 * MS, 0);
	assert_int_equal(d.state, CIA402_FAULT);
	assert_true(drive_emu_speed_cmd(&d) == 0.0);
	assert_int_equal(ul_ok(&d, 0x603F, 0, 2), 0x8130);
	assert_int_equal(d.n.master_losses, 1);
	bool emcy = false;
	for (size_t i = 0; i < nout; i++)
		emcy |= out[i].can_id == 0x080 + NODE && out[i].data[0] == 0x30 && out[i].data[1] == 0x81;
	assert_true(emcy);
	/* one event per loss: monitoring waits for the next heartbeat */
	drive_emu_tick(&d, 9000 * MS, 0);
	assert_int_equal(d.n.master_losses, 1);

	/* 3: quick stop; 2: switch-on disabled; 0: EMCY only, still running */
	const struct {
		int16_t option;
		enum cia402_state after;
	} r[] = { { 3, CIA402_QUICK_STOP }, { 2, CIA402_SWITCH_ON_DISABLED },
		  { 0, CIA402_OPERATION_ENABLED } };
	for (size_t k = 0; k < sizeof r / sizeof r[0]; k++) {
		enabled_watching(&d, r[k].option);
		master_heartbeat(&d, 2 * MS);
		nout = 0;
		drive_emu_tick(&d, 103 * MS, 0);
		assert_int_equal(d.state, r[k].after);
		assert_int_equal(d.n.master_losses, 1);
		assert_true(drive_emu_speed_cmd(&d) == (r[k].option ? 0.0 : 5.0));
		assert_true(nout >= 1);
	}
	/* reset communication turns the watch off again */
	nmt(&d, CO_NMT_RESET_COMM, NODE);
	assert_int_equal(ul_ok(&d, 0x1016, 1, 4), 0);
}

static void test_tpdo_timing_and_silent(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	nmt(&d, CO_NMT_START, NODE);
	for (int64_t t = 1; t <= 1000; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(d.n.tpdos, 500);
	assert_int_equal(d.n.heartbeats, 11);
	/* event timer 10 ms by SDO, ticks at 1 ms: 100 per second */
	assert_int_equal(dl(&d, 0x1800, 5, 2, 10), 0);
	uint64_t t0 = d.n.tpdos;
	for (int64_t t = 1001; t <= 2000; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(d.n.tpdos - t0, 100);
	/* ticks 7 ms apart: one TPDO per tick, never a burst to catch up */
	t0 = d.n.tpdos;
	nout = 0;
	drive_emu_tick(&d, 2100 * MS, 0);
	assert_int_equal(d.n.tpdos - t0, 1);
	/* silent: nothing periodic goes out; SDO is still answered */
	drive_emu_set_silent(&d, true);
	nout = 0;
	for (int64_t t = 2101; t <= 3000; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(nout, 0);
	assert_int_equal(ul_ok(&d, 0x1017, 0, 2), 100);
	drive_emu_set_silent(&d, false);
	nout = 0;
	for (int64_t t = 3001; t <= 3100; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_int_equal(nout, 11); /* 10 TPDOs and one heartbeat */
}

static void test_speed_demand_ramp(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	nmt(&d, CO_NMT_START, NODE);
	rpdo(&d, 0x0006, 0, 0);
	rpdo(&d, 0x0007, 0, 0);
	rpdo(&d, 0x000F, 1000, 0); /* 10 rad/s */
	drive_emu_tick(&d, 1 * MS, 0);
	assert_true(drive_emu_speed_cmd(&d) == 0.0); /* mode 0: no profile velocity yet */
	assert_int_equal(dl(&d, 0x6060, 0, 1, 3), 0);
	drive_emu_tick(&d, 2 * MS, 0);
	assert_true(drive_emu_speed_cmd(&d) == 10.0); /* no profile: at once */
	rpdo(&d, 0x000F, 0, 0);
	drive_emu_tick(&d, 3 * MS, 0);
	assert_true(drive_emu_speed_cmd(&d) == 0.0);
	/* accel 1000 units/s = 10 rad/s^2, decel 2000 units/s = 20 rad/s^2 */
	assert_int_equal(dl(&d, 0x6083, 0, 4, 1000), 0);
	assert_int_equal(dl(&d, 0x6084, 0, 4, 2000), 0);
	rpdo(&d, 0x000F, 1000, 0);
	int64_t t = 3;
	for (; t <= 503; t++)
		drive_emu_tick(&d, t * MS, drive_emu_speed_cmd(&d));
	assert_float_equal(drive_emu_speed_cmd(&d), 5.0, 1e-9);
	assert_int_equal(d.vel_actual, 499); /* the motor speed passed: the demand one tick before */
	for (; t <= 1200; t++)
		drive_emu_tick(&d, t * MS, 0);
	assert_float_equal(drive_emu_speed_cmd(&d), 10.0, 1e-12);
	rpdo(&d, 0x000F, -1000, 0);
	for (; t <= 1700; t++)
		drive_emu_tick(&d, t * MS, 0);
	/* at the deceleration (20 mrad/s a tick): through zero it stops at 0
	 * for one tick, never overshooting, then accelerates */
	assert_float_equal(drive_emu_speed_cmd(&d), 0.0, 0.02 + 1e-9);
	for (; t <= 2200; t++) {
		double was = drive_emu_speed_cmd(&d);
		drive_emu_tick(&d, t * MS, 0);
		assert_true(drive_emu_speed_cmd(&d) <= was); /* monotonic toward -10 */
	}
	assert_float_equal(drive_emu_speed_cmd(&d), -5.0, 0.0101);
	/* quick stop: demand 0 at once */
	rpdo(&d, 0x0002, -1000, 0);
	drive_emu_tick(&d, (t + 1) * MS, 0);
	assert_int_equal(d.state, CIA402_QUICK_STOP);
	assert_true(drive_emu_speed_cmd(&d) == 0.0);
	/* velocity actual rounds and saturates */
	drive_emu_tick(&d, (t + 2) * MS, -0.016);
	assert_int_equal(d.vel_actual, -2);
	drive_emu_tick(&d, (t + 3) * MS, 1e12);
	assert_int_equal(d.vel_actual, INT32_MAX);
}

static void test_reset_node_restores_defaults(void **state)
{
	(void)state;
	struct drive_emu d, ref;
	fresh(&ref);
	fresh(&d);
	nmt(&d, CO_NMT_START, NODE);
	assert_int_equal(dl(&d, 0x1017, 0, 2, 500), 0);
	assert_int_equal(dl(&d, 0x1800, 1, 4, 0x80000180 + NODE), 0);
	assert_int_equal(dl(&d, 0x1A00, 0, 1, 0), 0);
	assert_int_equal(dl(&d, 0x6060, 0, 1, 3), 0);
	rpdo(&d, 0x0006, 77, 0);
	drive_emu_fault(&d, 0x5000, 0);
	/* reset communication keeps the drive, resets the communication objects */
	nout = 0;
	nmt(&d, CO_NMT_RESET_COMM, NODE);
	expect(0, 0x700 + NODE, 1, (const uint8_t[]){ 0x00 });
	assert_int_equal(d.heartbeat_ms, 100);
	assert_int_equal(d.tpdo_map.n, 2);
	assert_int_equal(d.state, CIA402_FAULT);
	assert_int_equal(d.mode, 3);
	/* reset node: everything as after init */
	nout = 0;
	nmt(&d, CO_NMT_RESET_NODE, NODE);
	assert_int_equal(nout, 1);
	expect(0, 0x700 + NODE, 1, (const uint8_t[]){ 0x00 });
	assert_int_equal(d.nmt, ref.nmt);
	assert_int_equal(d.heartbeat_ms, ref.heartbeat_ms);
	assert_int_equal(d.rpdo_cob, ref.rpdo_cob);
	assert_int_equal(d.tpdo_cob, ref.tpdo_cob);
	assert_int_equal(d.tpdo_type, ref.tpdo_type);
	assert_int_equal(d.tpdo_ms, ref.tpdo_ms);
	assert_memory_equal(&d.rpdo_map, &ref.rpdo_map, sizeof d.rpdo_map);
	assert_memory_equal(&d.tpdo_map, &ref.tpdo_map, sizeof d.tpdo_map);
	assert_int_equal(d.state, ref.state);
	assert_int_equal(d.mode, ref.mode);
	assert_int_equal(d.target_vel, ref.target_vel);
	assert_int_equal(d.error_code, ref.error_code);
	assert_int_equal(d.error_reg, ref.error_reg);
	assert_int_equal(d.controlword, ref.controlword);
	/* a command to another node is not for this one */
	nmt(&d, CO_NMT_START, NODE + 1);
	assert_int_equal(d.nmt, CO_STATE_PREOP);
}

static void test_foreign_frames_counted(void **state)
{
	(void)state;
	struct drive_emu d;
	fresh(&d);
	nout = 0;
	struct can_frame f[] = {
		{ .can_id = 0x600 + NODE + 1, .len = 8, .data = { 0x40, 0x00, 0x10 } },
		{ .can_id = (0x600 + NODE) | CAN_EFF_FLAG, .len = 8, .data = { 0x40, 0x00, 0x10 } },
		{ .can_id = (0x600 + NODE) | CAN_RTR_FLAG, .len = 0 },
		{ .can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF, .len = 8 },
		{ .can_id = 0x180 + NODE, .len = 6 },
		{ .can_id = 0x700 + NODE, .len = 1 },
		{ .can_id = 0x000, .len = 1, .data = { 0x01 } },
		{ .can_id = 0x000, .len = 2, .data = { 0x55, NODE } },
	};
	for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
		drive_emu_rx(&d, &f[i], 0);
	assert_int_equal(nout, 0);
	assert_int_equal(d.n.ignored, 8);
	assert_int_equal(d.n.sdo_requests + d.n.rpdos + d.n.rpdos_ignored + d.n.nmt_commands, 0);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_boot_up_and_heartbeat),
		cmocka_unit_test(test_sdo_every_object),
		cmocka_unit_test(test_mapping_rules),
		cmocka_unit_test(test_pdos_only_in_operational),
		cmocka_unit_test(test_402_transitions),
		cmocka_unit_test(test_fault_emcy_and_reset),
		cmocka_unit_test(test_master_heartbeat_consumer),
		cmocka_unit_test(test_tpdo_timing_and_silent),
		cmocka_unit_test(test_speed_demand_ramp),
		cmocka_unit_test(test_reset_node_restores_defaults),
		cmocka_unit_test(test_foreign_frames_counted),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
