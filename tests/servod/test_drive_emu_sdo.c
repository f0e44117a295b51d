/*
 * test_drive_emu_sdo.c - the emulated CiA 402 drive's object dictionary
 * over SDO on byte-exact frames: the upload and download of every object
 * (values read back, the controlword applied), each abort with its code
 * (no object, no sub-index, read-only, length, range, a segmented download,
 * an unknown command specifier), a client's abort not answered, a short
 * frame not an SDO; and the PDO mapping rules (no change while the PDO is
 * valid, entries locked until the count is 0, what cannot be mapped, a new
 * RPDO and TPDO mapping used in operational, more than 64 bits refused).
 */
#include <string.h>

#include "drivers/servo/drive_emu.h"
#include "tests/servod/drive_emu_frames.h"
#include "tests/testutil.h"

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

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sdo_every_object),
		cmocka_unit_test(test_mapping_rules),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
