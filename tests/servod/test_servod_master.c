/*
 * test_servod_master.c - servod's master logic against the emulated drive
 * in one process, on a simulated 1 ms clock, no I/O (servod_master_sim.h;
 * its faults: test_servod_master_faults): the bring-up from
 * switch-on-disabled to operation enabled with every object the start-up
 * writes, the ramped command (rounded to the velocity unit), a stale
 * command ramping down and back, a drive that reboots or is sent to
 * pre-operational (configured and started again, no second NMT start for a
 * heartbeat sent before the first), SDO aborts and timeouts with retries
 * and the back-off, no drive at all (NMT reset node every second) and a
 * drive found operational, and the stop (in time, late with a motor that
 * does not stop, at once without a drive).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/servo/drive_emu.h"
#include "drivers/servo/servod_master.h"
#include "tests/servod/servod_master_sim.h"
#include "tests/testutil.h"

static void test_bring_up(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_start(s, true);
	/* the boot-up was seen; on this instant bus the whole start-up is done */
	assert_int_equal(s->m.phase, SERVOD_RUN);
	assert_int_equal(s->m.n.startups, 1);
	int ms = until_enabled(s, 1000);
	assert_true(ms > 0 && ms < 100);
	assert_true(s->m.enabled_once);
	assert_int_equal(s->d.state, CIA402_OPERATION_ENABLED);
	assert_int_equal(s->d.nmt, CO_STATE_OPERATIONAL);
	assert_int_equal(s->d.heartbeat_ms, 100);
	assert_int_equal(s->d.tpdo_ms, 1);
	assert_int_equal(s->d.tpdo_type, 255);
	assert_int_equal(s->d.mode, CIA402_MODE_PROFILE_VELOCITY);
	/* the drive watches servod's heartbeat and faults without it */
	assert_int_equal(s->d.hb_consumer, 0x7F << 16 | 100);
	assert_int_equal(s->d.abort_option, 1);
	assert_int_equal(s->d.rpdo_cob, 0x201);
	assert_int_equal(s->d.tpdo_cob, 0x181);
	assert_memory_equal(&s->d.rpdo_map, &servod_boot_rpdo_map, sizeof s->d.rpdo_map);
	assert_memory_equal(&s->d.tpdo_map, &servod_boot_tpdo_map, sizeof s->d.tpdo_map);
	/* shutdown, switch on, enable operation: in that order, nothing else */
	assert_int_equal(s->ncws, 3);
	assert_int_equal(s->cws[0], CIA402_CW_SHUTDOWN);
	assert_int_equal(s->cws[1], CIA402_CW_SWITCH_ON);
	assert_int_equal(s->cws[2], CIA402_CW_ENABLE);
	assert_int_equal(s->m.n.sdo_aborts, 0);
	assert_int_equal(s->d.n.sdo_aborts, 0);
	assert_int_equal(s->nmt_cmds[CO_NMT_START], 1);
	assert_int_equal(s->rec.nmt_state, CO_STATE_BOOTUP); /* the last heartbeat's */
	run_ms(s, 101);
	assert_int_equal(s->rec.nmt_state, CO_STATE_OPERATIONAL);
	assert_int_equal(s->rec.cia402_state, CIA402_OPERATION_ENABLED);
	assert_int_equal(s->rec.statusword, 0x0237);
	assert_int_equal(s->rec.controlword, 0x000F);
	assert_true(s->rec.omega1_rad_s == 0.0);
	assert_int_equal(s->rec.flags, CH_SERVO_ENABLED | CH_SERVO_CMD_STALE); /* no cmd yet */
	assert_int_equal(s->m.n.ignored, 0);
}

static void test_follows_command_with_ramp(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_turning(s, 100);
	/* 50 rad/s^2 for 100 periods of 1 ms */
	assert_float_equal(s->rec.omega1_cmd_rad_s, 5.0, 1e-9);
	assert_int_equal(s->d.target_vel, 500);
	run_ms(s, 200);
	assert_float_equal(s->rec.omega1_cmd_rad_s, 10.0, 1e-12);
	assert_int_equal(s->d.target_vel, 1000);
	assert_float_equal(s->rec.omega1_rad_s, 10.0, 1e-9); /* velocity actual by TPDO */
	assert_int_equal(s->rec.flags, CH_SERVO_ENABLED);
	/* rounding to the unit: 1.23456 rad/s is 123 units */
	s->cmd = 1.23456;
	run_ms(s, 300);
	assert_int_equal(s->d.target_vel, 123);
	s->cmd = -5;
	run_ms(s, 60);
	assert_float_equal(s->rec.omega1_cmd_rad_s, 1.23456 - 3.0, 1e-9);
	run_ms(s, 200);
	assert_int_equal(s->d.target_vel, -500);
}

static void test_stale_command_ramps_down(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_turning(s, 300);
	s->fresh = false; /* the daemon judged cmd stale (old heartbeat, dead writer, none) */
	run_ms(s, 500);
	assert_float_equal(s->rec.omega1_cmd_rad_s, 5.0, 1e-9); /* 10 rad/s^2 */
	assert_true(s->rec.flags & CH_SERVO_CMD_STALE);
	assert_true(s->rec.flags & CH_SERVO_ENABLED);
	run_ms(s, 600);
	assert_true(s->rec.omega1_cmd_rad_s == 0.0);
	assert_int_equal(s->d.target_vel, 0);
	s->fresh = true;
	run_ms(s, 100);
	assert_float_equal(s->rec.omega1_cmd_rad_s, 5.0, 1e-9);
	assert_false(s->rec.flags & CH_SERVO_CMD_STALE);
}

static void test_drive_reboots(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_enabled(s);
	drive_boot(s); /* power cycle: boot-up, defaults */
	deliver(s);
	assert_int_equal(s->m.n.startups, 2);
	assert_int_equal(s->m.phase, SERVOD_RUN);
	assert_true(until_enabled(s, 1000) > 0);
	assert_int_equal(s->d.heartbeat_ms, 100);
	assert_non_null(strstr(s->log, "booted again"));
	/* someone sends the drive to pre-operational: servod starts it again */
	struct can_frame f;
	co_nmt_encode(&f, CO_NMT_PREOP, NODE);
	drive_emu_rx(&s->d, &f, s->now);
	run_ms(s, 150);
	assert_int_equal(s->d.nmt, CO_STATE_OPERATIONAL);
	assert_non_null(strstr(s->log, "left operational"));
	/* a pre-operational heartbeat within 20 ms of the NMT start was sent
	 * before the drive had it: no second start */
	uint64_t starts = s->nmt_cmds[CO_NMT_START];
	struct can_frame hb;
	co_heartbeat_encode(&hb, NODE, CO_STATE_PREOP);
	servod_master_rx(&s->m, &hb, s->m.start_ns + 19 * MS);
	assert_int_equal(s->nmt_cmds[CO_NMT_START], starts);
	servod_master_rx(&s->m, &hb, s->m.start_ns + 21 * MS);
	assert_int_equal(s->nmt_cmds[CO_NMT_START], starts + 1);
	s->nd = 0;
}

static void test_sdo_abort_and_timeout(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_start(s, false);
	s->abort_mode_left = 1;
	drive_boot(s);
	deliver(s);
	int ms = until_enabled(s, 3000);
	assert_true(ms > 1000 && ms < 1200); /* one back-off of 1 s */
	assert_int_equal(s->m.n.sdo_aborts, 1);
	assert_int_equal(s->rec.sdo_aborts, 1);
	assert_int_equal(s->m.n.startups, 2);
	assert_non_null(strstr(s->log, "aborted by the drive: 0x06090030 invalid value for parameter"));
	assert_non_null(strstr(s->log, "0x6060"));

	/* answers lost: the request 3 times (sdo_retries 2) 100 ms apart, then
	 * an abort 0x05040000 to the server */
	sim_start(s, false);
	s->drop_sdo = true;
	drive_boot(s);
	deliver(s);
	run_ms(s, 350);
	assert_int_equal(s->sdo_req_by_index[0x10], 3); /* 0x1017 */
	assert_int_equal(s->sdo_client_aborts, 1);
	assert_int_equal(s->m.n.sdo_aborts, 1);
	assert_int_equal(s->m.phase, SERVOD_BACKOFF);
	assert_non_null(strstr(s->log, "no answer after 3 tries of 0.1 s"));
	s->drop_sdo = false;
	assert_true(until_enabled(s, 2000) > 0);
}

static void test_no_drive_then_one(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_start(s, false);
	run_ms(s, 999);
	assert_int_equal(s->nmt_cmds[CO_NMT_RESET_NODE], 0);
	run_ms(s, 2);
	assert_int_equal(s->nmt_cmds[CO_NMT_RESET_NODE], 1);
	run_ms(s, 1000);
	assert_int_equal(s->nmt_cmds[CO_NMT_RESET_NODE], 2);
	assert_int_equal(s->rec.nmt_state, SERVOD_NMT_UNKNOWN);
	assert_int_equal(s->rec.cia402_state, CIA402_UNKNOWN);
	assert_true(isnan(s->rec.omega1_rad_s));
	assert_int_equal(s->rec.flags & CH_SERVO_ENABLED, 0);
	assert_non_null(strstr(s->log, "NMT reset node"));
	drive_boot(s);
	assert_true(until_enabled(s, 1000) > 0);
	/* a drive found operational (a previous servod) is sent to pre-operational first */
	sim_start(s, false);
	drive_boot(s);
	struct can_frame f;
	co_nmt_encode(&f, CO_NMT_START, NODE);
	drive_emu_rx(&s->d, &f, s->now);
	s->nm = 0; /* the boot-up was missed */
	assert_true(until_enabled(s, 1000) > 0);
	assert_int_equal(s->nmt_cmds[CO_NMT_PREOP], 1);
}

static void test_stop(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_turning(s, 300);
	servod_master_stop(&s->m, s->now);
	int ms = 0;
	while (!servod_master_done(&s->m) && ms < 5000) {
		step(s);
		ms++;
	}
	/* 10 rad/s at 10 rad/s^2, then a period or two for the shutdown */
	assert_true(ms >= 1000 && ms <= 1010);
	assert_false(s->m.stop_late);
	assert_int_equal(s->last_cw, CIA402_CW_SHUTDOWN);
	assert_int_equal(s->d.state, CIA402_READY);
	assert_int_equal(s->d.nmt, CO_STATE_PREOP);
	assert_int_equal(s->nmt_cmds[CO_NMT_PREOP], 1);
	assert_true(s->d.demand_rad_s == 0.0);
	/* nothing more is sent */
	size_t n = s->ncws;
	run_ms(s, 10);
	assert_int_equal(s->ncws, n);

	/* a motor that does not stop: bounded, quick stop, late */
	sim_turning(s, 300);
	s->motor_stuck = true;
	servod_master_stop(&s->m, s->now);
	ms = 0;
	while (!servod_master_done(&s->m) && ms < 5000) {
		step(s);
		ms++;
	}
	assert_true(ms >= 2000 && ms <= 2002);
	assert_true(s->m.stop_late);
	assert_int_equal(s->last_cw, CIA402_CW_QUICK_STOP);
	assert_int_equal(s->d.state, CIA402_QUICK_STOP);

	/* before the drive was there: done at once */
	sim_start(s, false);
	run_ms(s, 10);
	servod_master_stop(&s->m, s->now);
	assert_true(servod_master_done(&s->m));
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bring_up),
		cmocka_unit_test(test_follows_command_with_ramp),
		cmocka_unit_test(test_stale_command_ramps_down),
		cmocka_unit_test(test_drive_reboots),
		cmocka_unit_test(test_sdo_abort_and_timeout),
		cmocka_unit_test(test_no_drive_then_one),
		cmocka_unit_test(test_stop),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
