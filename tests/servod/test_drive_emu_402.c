/*
 * test_drive_emu_402.c - the emulated drive's CiA 402 device behaviour on
 * byte-exact frames: the 402 transitions through RPDO1 (statusword for each
 * controlword, no jump from switch-on disabled), a fault with its EMCY, the
 * demand at 0 and the reset on a rising edge of controlword bit 7 only;
 * the CiA 301 heartbeat consumer (0x1016.1) with the reaction of 0x6007
 * (fault, disable, quick stop or EMCY only; bad entries refused; watching
 * from the master's first heartbeat, one event per loss, off after reset
 * communication); the speed demand's ramp (profile velocity only, the
 * acceleration and deceleration, through zero without overshoot, quick stop
 * at once) and velocity actual rounded and saturated.
 */
#include <string.h>

#include "drivers/servo/drive_emu.h"
#include "tests/servod/drive_emu_frames.h"
#include "tests/testutil.h"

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

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_402_transitions),
		cmocka_unit_test(test_fault_emcy_and_reset),
		cmocka_unit_test(test_master_heartbeat_consumer),
		cmocka_unit_test(test_speed_demand_ramp),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
