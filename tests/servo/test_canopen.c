/*
 * test_canopen.c - the CANopen and CiA 402 codecs on byte-exact frames:
 * NMT, heartbeat, EMCY, expedited SDO in both directions and aborts, PDO
 * mapping words and packing, the statusword decode of every state and the
 * controlword sequences that take a drive to operation and out of a fault.
 */
#include <string.h>

#include "drivers/servo/canopen.h"
#include "drivers/servo/cia402.h"
#include "tests/testutil.h"

static void expect_frame(const struct can_frame *f, canid_t id, const uint8_t *bytes, uint8_t len)
{
	assert_int_equal(f->can_id, id);
	assert_int_equal(f->len, len);
	assert_memory_equal(f->data, bytes, len);
}

static void test_nmt_and_heartbeat(void **state)
{
	(void)state;
	struct can_frame f;
	co_nmt_encode(&f, CO_NMT_START, 5);
	expect_frame(&f, 0x000, (const uint8_t[]){ 0x01, 0x05 }, 2);
	co_nmt_encode(&f, CO_NMT_RESET_COMM, 0);
	expect_frame(&f, 0x000, (const uint8_t[]){ 0x82, 0x00 }, 2);
	co_heartbeat_encode(&f, 5, CO_STATE_OPERATIONAL);
	expect_frame(&f, 0x705, (const uint8_t[]){ 0x05 }, 1);
	enum co_nmt_state st;
	assert_int_equal(co_heartbeat_decode(&f, 5, &st), 0);
	assert_int_equal(st, CO_STATE_OPERATIONAL);
	assert_int_equal(co_heartbeat_decode(&f, 6, &st), -1); /* another node */
	f.data[0] = 0x85;                                      /* toggle bit set */
	assert_int_equal(co_heartbeat_decode(&f, 5, &st), 0);
	assert_int_equal(st, CO_STATE_OPERATIONAL);
	f.data[0] = 0x33;
	assert_int_equal(co_heartbeat_decode(&f, 5, &st), -1);
	f.data[0] = 0x7F;
	f.len = 2;
	assert_int_equal(co_heartbeat_decode(&f, 5, &st), -1);
	f.len = 1;
	f.can_id = 0x705 | CAN_RTR_FLAG;
	assert_int_equal(co_heartbeat_decode(&f, 5, &st), -1);
	assert_string_equal(co_nmt_state_name(CO_STATE_PREOP), "pre-operational");
}

static void test_emcy(void **state)
{
	(void)state;
	struct can_frame f;
	struct co_emcy e = { .code = 0x2310, .reg = 0x03, .vendor = { 1, 2, 3, 4, 5 } }, d;
	co_emcy_encode(&f, 5, &e);
	expect_frame(&f, 0x085, (const uint8_t[]){ 0x10, 0x23, 0x03, 1, 2, 3, 4, 5 }, 8);
	assert_int_equal(co_emcy_decode(&f, 5, &d), 0);
	assert_int_equal(d.code, 0x2310);
	assert_int_equal(d.reg, 3);
	assert_string_equal(co_emcy_class(d.code), "current");
	assert_string_equal(co_emcy_class(0x4210), "temperature");
	assert_string_equal(co_emcy_class(0x0000), "error reset or no error");
	f.len = 7;
	assert_int_equal(co_emcy_decode(&f, 5, &d), -1);
}

static void test_sdo_expedited(void **state)
{
	(void)state;
	struct can_frame f;
	struct co_sdo s = { .kind = CO_SDO_DOWNLOAD_REQ, .index = 0x6060, .sub = 0, .size = 1, .value = 3 };
	assert_int_equal(co_sdo_encode_request(&f, 5, &s), 0);
	expect_frame(&f, 0x605, (const uint8_t[]){ 0x2F, 0x60, 0x60, 0x00, 0x03, 0, 0, 0 }, 8);
	s = (struct co_sdo){ .kind = CO_SDO_DOWNLOAD_REQ, .index = 0x60FF, .size = 4, .value = 0xFFFFFC18 };
	assert_int_equal(co_sdo_encode_request(&f, 5, &s), 0); /* -1000 */
	expect_frame(&f, 0x605, (const uint8_t[]){ 0x23, 0xFF, 0x60, 0x00, 0x18, 0xFC, 0xFF, 0xFF }, 8);
	s = (struct co_sdo){ .kind = CO_SDO_DOWNLOAD_REQ, .index = 0x1017, .size = 2, .value = 100 };
	assert_int_equal(co_sdo_encode_request(&f, 5, &s), 0);
	expect_frame(&f, 0x605, (const uint8_t[]){ 0x2B, 0x17, 0x10, 0x00, 0x64, 0, 0, 0 }, 8);
	struct co_sdo d;
	assert_int_equal(co_sdo_decode_request(&f, 5, &d), CO_SDO_OK);
	assert_int_equal(d.kind, CO_SDO_DOWNLOAD_REQ);
	assert_int_equal(d.index, 0x1017);
	assert_int_equal(d.size, 2);
	assert_int_equal(d.value, 100);

	s = (struct co_sdo){ .kind = CO_SDO_UPLOAD_REQ, .index = 0x6041 };
	assert_int_equal(co_sdo_encode_request(&f, 5, &s), 0);
	expect_frame(&f, 0x605, (const uint8_t[]){ 0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0 }, 8);
	assert_int_equal(co_sdo_decode_request(&f, 5, &d), CO_SDO_OK);
	assert_int_equal(d.kind, CO_SDO_UPLOAD_REQ);

	/* the drive's answers */
	s = (struct co_sdo){ .kind = CO_SDO_UPLOAD_RESP, .index = 0x6041, .size = 2, .value = 0x0237 };
	assert_int_equal(co_sdo_encode_response(&f, 5, &s), 0);
	expect_frame(&f, 0x585, (const uint8_t[]){ 0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0 }, 8);
	assert_int_equal(co_sdo_decode_response(&f, 5, &d), CO_SDO_OK);
	assert_int_equal(d.kind, CO_SDO_UPLOAD_RESP);
	assert_int_equal(d.value, 0x0237);
	s = (struct co_sdo){ .kind = CO_SDO_DOWNLOAD_RESP, .index = 0x6060 };
	assert_int_equal(co_sdo_encode_response(&f, 5, &s), 0);
	expect_frame(&f, 0x585, (const uint8_t[]){ 0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0 }, 8);
	s = (struct co_sdo){ .kind = CO_SDO_ABORT, .index = 0x2000, .sub = 1, .value = CO_ABORT_NO_OBJECT };
	assert_int_equal(co_sdo_encode_response(&f, 5, &s), 0);
	expect_frame(&f, 0x585, (const uint8_t[]){ 0x80, 0x00, 0x20, 0x01, 0x00, 0x00, 0x02, 0x06 }, 8);
	assert_int_equal(co_sdo_decode_response(&f, 5, &d), CO_SDO_OK);
	assert_int_equal(d.kind, CO_SDO_ABORT);
	assert_string_equal(co_abort_text(d.value), "object does not exist in the object dictionary");
	assert_string_equal(co_abort_text(0x12345678), "unknown abort code");

	/* an expedited upload without a size: 4 bytes */
	const uint8_t nosize[] = { 0x42, 0x6C, 0x60, 0x00, 0x10, 0x27, 0x00, 0x00 };
	f.can_id = 0x585;
	f.len = 8;
	memcpy(f.data, nosize, 8);
	assert_int_equal(co_sdo_decode_response(&f, 5, &d), CO_SDO_OK);
	assert_int_equal(d.size, 4);
	assert_int_equal(d.value, 10000);
	/* segmented, wrong length, another node: refused with their verdicts */
	f.data[0] = 0x41;
	assert_int_equal(co_sdo_decode_response(&f, 5, &d), CO_SDO_UNSUPPORTED);
	f.len = 4;
	assert_int_equal(co_sdo_decode_response(&f, 5, &d), CO_SDO_BAD_LENGTH);
	assert_int_equal(co_sdo_decode_response(&f, 6, &d), CO_SDO_NOT_SDO);
	/* a client never sends responses */
	s.kind = CO_SDO_UPLOAD_RESP;
	assert_int_equal(co_sdo_encode_request(&f, 5, &s), -1);
}

static void test_pdo_mapping_and_packing(void **state)
{
	(void)state;
	struct co_pdo_map rx = { 2, { { 0x6040, 0, 16 }, { 0x60FF, 0, 32 } } };
	assert_int_equal(co_map_word(&rx.e[0]), 0x60400010);
	assert_int_equal(co_map_word(&rx.e[1]), 0x60FF0020);
	assert_int_equal(co_pdo_bytes(&rx), 6);
	uint32_t v[2] = { 0x000F, (uint32_t)-1500 };
	struct can_frame f;
	assert_int_equal(co_pdo_pack(&f, CO_COB_RPDO(1) + 5, &rx, v), 0);
	expect_frame(&f, 0x205, (const uint8_t[]){ 0x0F, 0x00, 0x24, 0xFA, 0xFF, 0xFF }, 6);
	uint32_t back[2];
	assert_int_equal(co_pdo_unpack(&f, &rx, back), 0);
	assert_int_equal(back[0], 0x000F);
	assert_int_equal((int32_t)back[1], -1500);
	f.len = 5;
	assert_int_equal(co_pdo_unpack(&f, &rx, back), -1);
	struct co_pdo_map bad = { 1, { { 0x6040, 0, 12 } } };
	assert_int_equal(co_pdo_bytes(&bad), -1);
	struct co_pdo_map big = { 3, { { 1, 0, 32 }, { 2, 0, 32 }, { 3, 0, 8 } } };
	assert_int_equal(co_pdo_bytes(&big), -1);
	assert_int_equal(CO_COB_TPDO(1), 0x180);
	assert_int_equal(CO_COB_TPDO(4), 0x480);
	assert_int_equal(CO_COB_RPDO(4), 0x500);
}

static void test_statusword_decode(void **state)
{
	(void)state;
	const struct {
		uint16_t sw;
		enum cia402_state s;
	} cases[] = {
		{ 0x0000, CIA402_NOT_READY },	      { 0x0250, CIA402_SWITCH_ON_DISABLED },
		{ 0x0231, CIA402_READY },	      { 0x0233, CIA402_SWITCHED_ON },
		{ 0x0237, CIA402_OPERATION_ENABLED }, { 0x0217, CIA402_QUICK_STOP },
		{ 0x021F, CIA402_FAULT_REACTION },    { 0x0218, CIA402_FAULT },
		{ 0x0208, CIA402_FAULT },	      { 0x0001, CIA402_UNKNOWN },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
		assert_int_equal(cia402_decode(cases[i].sw), cases[i].s);
	for (int s = CIA402_NOT_READY; s <= CIA402_FAULT; s++)
		assert_int_equal(cia402_decode(cia402_statusword((enum cia402_state)s)), s);
}

/* Drives the emulated state machine with the master's controlwords. */
static int run_to(enum cia402_state *s, enum cia402_state to, uint16_t *cw, int max_steps)
{
	for (int i = 0; i < max_steps; i++) {
		int done;
		uint16_t next = cia402_next(*s, to, *cw, &done);
		if (done)
			return i;
		*s = cia402_apply(*s, next, *cw);
		*cw = next;
	}
	return -1;
}

static void test_state_machine_sequences(void **state)
{
	(void)state;
	enum cia402_state s = CIA402_SWITCH_ON_DISABLED;
	uint16_t cw = 0;
	assert_int_equal(cia402_next(s, CIA402_OPERATION_ENABLED, cw, &(int){ 0 }), CIA402_CW_SHUTDOWN);
	assert_int_equal(run_to(&s, CIA402_OPERATION_ENABLED, &cw, 10), 3); /* shutdown, switch on, enable */
	assert_int_equal(s, CIA402_OPERATION_ENABLED);
	assert_int_equal(cw, CIA402_CW_ENABLE);
	assert_true(run_to(&s, CIA402_QUICK_STOP, &cw, 10) == 1);
	assert_int_equal(s, CIA402_QUICK_STOP);
	/* a fault: reset on a rising edge, then all the way back up */
	s = CIA402_FAULT;
	cw = CIA402_CW_FAULT_RESET; /* left set by an earlier attempt */
	int done;
	assert_int_equal(cia402_next(s, CIA402_OPERATION_ENABLED, cw, &done), 0x0000);
	assert_int_equal(cia402_apply(s, CIA402_CW_FAULT_RESET, CIA402_CW_FAULT_RESET), CIA402_FAULT);
	assert_true(run_to(&s, CIA402_OPERATION_ENABLED, &cw, 10) > 0);
	assert_int_equal(s, CIA402_OPERATION_ENABLED);
	/* disable voltage from anywhere */
	assert_int_equal(cia402_apply(CIA402_OPERATION_ENABLED, CIA402_CW_DISABLE_VOLTAGE, cw),
			 CIA402_SWITCH_ON_DISABLED);
	assert_int_equal(cia402_apply(CIA402_OPERATION_ENABLED, CIA402_CW_DISABLE_OPERATION, cw),
			 CIA402_SWITCHED_ON);
	assert_string_equal(cia402_state_name(CIA402_FAULT), "fault");
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nmt_and_heartbeat),
		cmocka_unit_test(test_emcy),
		cmocka_unit_test(test_sdo_expedited),
		cmocka_unit_test(test_pdo_mapping_and_packing),
		cmocka_unit_test(test_statusword_decode),
		cmocka_unit_test(test_state_machine_sequences),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
