/*
 * test_drive_emu.c - the emulated CiA 402 drive's communication on
 * byte-exact frames (its SDO objects: test_drive_emu_sdo; its CiA 402
 * device behaviour: test_drive_emu_402): the boot-up and the heartbeat
 * (every 100 ms in pre-operational, none with 0x1017 = 0), PDOs only in NMT
 * operational (RPDOs before it ignored and counted, short RPDOs not
 * applied, stopped: neither PDO nor SDO, heartbeat 0x04; a TPDO made not
 * valid not sent), TPDO timing (the event timer, one TPDO per late tick,
 * never a burst), the silent hook (nothing periodic, SDO still answered),
 * reset communication and reset node restoring the defaults, NMT commands
 * for another node ignored, foreign frames counted and never answered.
 */
#include <linux/can/error.h>
#include <string.h>

#include "drivers/servo/drive_emu.h"
#include "tests/servod/drive_emu_frames.h"
#include "tests/testutil.h"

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
		cmocka_unit_test(test_pdos_only_in_operational),
		cmocka_unit_test(test_tpdo_timing_and_silent),
		cmocka_unit_test(test_reset_node_restores_defaults),
		cmocka_unit_test(test_foreign_frames_counted),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
