/*
 * test_servod_master_faults.c - servod's master logic against the emulated
 * drive's faults, in one process on a simulated 1 ms clock, no I/O
 * (servod_master_sim.h; the normal running: test_servod_master): the drive
 * stopping on its own when servod's heartbeat stops (0x1016.1 / 0x6007) and
 * enabled again when servod is back; fault reset on rising edges at
 * fault_reset_s and at most fault_resets_max times, then giving up, said
 * why; a reset that does not clear; a lost heartbeat flagged within the
 * timeout, the stale ramp, and its recovery without a new start-up; a drive
 * found in fault at start-up; bus-off and error-passive error frames, and
 * garbage frames counted and logged at powers of two.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/servo/drive_emu.h"
#include "drivers/servo/servod_master.h"
#include "tests/servod/servod_master_sim.h"
#include "tests/testutil.h"

/* servod dead or hung: its heartbeat stops, the drive faults on its own
 * (0x1016.1 / 0x6007) and the motor stops; servod back, it resets the
 * fault and enables the drive again. */
static void test_drive_stops_without_servod(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_turning(s, 300);
	assert_float_equal(s->omega, 10.0, 1e-9);
	const uint64_t hb = s->m.n.heartbeats_sent;
	assert_true(hb >= 15 && s->d.n.master_heartbeats >= 15); /* one per 20 ms */
	/* servod stops: only the drive's time passes */
	int ms = 0;
	for (; ms < 1000 && s->d.state != CIA402_FAULT; ms++) {
		s->now += MS;
		drive_emu_tick(&s->d, s->now, s->omega);
		s->omega = drive_emu_speed_cmd(&s->d);
		s->nm = 0; /* nobody reads the drive's frames */
	}
	print_message("drive faulted %d ms after servod's last period\n", ms);
	assert_true(ms > 80 && ms <= 121); /* 100 ms after the last heartbeat */
	assert_int_equal(s->d.error_code, 0x8130);
	assert_true(s->omega == 0.0);
	/* servod back: the fault is seen, reset after fault_reset_s, enabled */
	ms = until_enabled(s, 2000);
	assert_true(ms > 0);
	assert_int_equal(s->d.n.fault_resets, 1);
	run_ms(s, 500);
	assert_float_equal(s->omega, 10.0, 1e-9);
	assert_int_equal(s->d.n.master_losses, 1);
}

static void test_fault_reset_policy(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_turning(s, 300);
	drive_emu_fault(&s->d, 0x2310, s->now);
	int ms = until_flags(s, CH_SERVO_FAULT, CH_SERVO_FAULT, 100);
	assert_true(ms > 0 && ms <= 3);
	assert_int_equal(s->rec.error_code, 0x2310);
	assert_int_equal(s->rec.emcy_count, 1);
	assert_true(s->rec.omega1_cmd_rad_s == 0.0);
	assert_false(s->rec.flags & CH_SERVO_ENABLED);
	assert_int_equal(s->rec.controlword, CIA402_CW_DISABLE_VOLTAGE);
	/* no reset before fault_reset_s */
	run_ms(s, 480);
	assert_int_equal(s->cw_rises, 0);
	assert_int_equal(s->d.state, CIA402_FAULT);
	ms = until_enabled(s, 200);
	assert_true(ms > 0);
	assert_int_equal(s->cw_rises, 1);
	assert_int_equal(s->d.n.fault_resets, 1);
	assert_int_equal(s->rec.error_code, 0); /* the EMCY of the reset */
	assert_int_equal(s->rec.emcy_count, 2);
	assert_non_null(strstr(s->log, "fault reset 1 of at most 2"));
	run_ms(s, 100);
	assert_float_equal(s->rec.omega1_cmd_rad_s, 5.0, 0.11); /* ramping up from 0 again */
	/* second fault: the last reset allowed */
	drive_emu_fault(&s->d, 0x4310, s->now);
	assert_true(until_enabled(s, 1000) > 0);
	assert_int_equal(s->cw_rises, 2);
	/* third: stays in fault, flagged, said why */
	drive_emu_fault(&s->d, 0x4310, s->now);
	run_ms(s, 3000);
	assert_int_equal(s->cw_rises, 2);
	assert_int_equal(s->d.state, CIA402_FAULT);
	assert_true(s->rec.flags & CH_SERVO_FAULT);
	assert_true(s->rec.omega1_cmd_rad_s == 0.0);
	assert_non_null(strstr(s->log, "giving up after 2 fault reset(s)"));
	assert_non_null(strstr(s->log, "0x4310 (temperature)"));
}

static void test_reset_that_does_not_clear(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_enabled(s);
	drive_emu_fault(&s->d, 0x2310, s->now);
	run_ms(s, 10);
	s->connected = false; /* the drive hears nothing now: resets cannot work */
	s->d.last_tick_ns = s->now;
	run_ms(s, 2000);
	/* edge at 0.5 s, held 0.5 s, dropped, the next edge 0.5 s later: 2 in 2 s */
	assert_int_equal(s->cw_rises, 2);
	assert_non_null(strstr(s->log, "fault reset 1 did not clear the fault"));
}

static void test_heartbeat_lost_and_back(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_turning(s, 300);
	drive_emu_set_silent(&s->d, true);
	int ms = until_flags(s, CH_SERVO_HEARTBEAT_LOST, CH_SERVO_HEARTBEAT_LOST, 1000);
	/* the last heartbeat came up to 100 ms before; the timeout is 350 ms */
	assert_true(ms >= 250 && ms <= 352);
	assert_false(s->rec.flags & CH_SERVO_ENABLED);
	assert_non_null(strstr(s->log, "SAFETY: no heartbeat from node 1"));
	double w = s->rec.omega1_cmd_rad_s;
	run_ms(s, 200);
	assert_true(isnan(s->rec.omega1_rad_s)); /* no TPDO for more than 350 ms */
	assert_float_equal(s->rec.omega1_cmd_rad_s, w - 2.0, 1e-9); /* the stale ramp */
	drive_emu_set_silent(&s->d, false);
	ms = until_flags(s, CH_SERVO_HEARTBEAT_LOST, 0, 1000);
	assert_true(ms > 0 && ms <= 101);
	assert_true(until_enabled(s, 10) > 0);
	assert_int_equal(s->m.n.startups, 1); /* nothing to configure again */
	run_ms(s, 100);
	assert_true(s->rec.omega1_cmd_rad_s > w - 2.0); /* following the command again */
}

static void test_drive_found_in_fault(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_start(s, false);
	drive_boot(s);
	drive_emu_fault(&s->d, 0x7500, s->now); /* before servod heard anything */
	s->nm = 0; /* boot-up and EMCY missed: the next heartbeat (50 ms) finds it */
	run_ms(s, 55);
	assert_int_equal(s->m.phase, SERVOD_RUN);
	assert_int_equal(s->rec.emcy_count, 0);
	assert_int_equal(s->rec.error_code, 0x7500); /* 0x603F read at start-up */
	assert_true(s->rec.flags & CH_SERVO_FAULT);
	assert_non_null(strstr(s->log, "error code 0x7500: additional modules"));
	int ms = until_enabled(s, 2000);
	assert_true(ms >= 490 && ms <= 505); /* fault_reset_s after the start-up (5 ms ago) */
	assert_int_equal(s->cw_rises, 1);
}

static void test_bus_off_and_garbage(void **state)
{
	(void)state;
	struct sim *s = &S;
	sim_turning(s, 300);
	struct can_frame e;
	can_error_frame(&e, CANE_BUS_OFF);
	servod_master_rx(&s->m, &e, s->now);
	run_ms(s, 100);
	assert_true(s->rec.flags & CH_SERVO_BUS_OFF);
	assert_float_equal(s->rec.omega1_cmd_rad_s, 9.0, 1e-9); /* the stale ramp */
	assert_non_null(strstr(s->log, "SAFETY: CAN bus-off"));
	can_error_frame(&e, CANE_RESTARTED);
	servod_master_rx(&s->m, &e, s->now);
	run_ms(s, 1);
	assert_false(s->rec.flags & CH_SERVO_BUS_OFF);
	/* error-passive, then it clears by itself once heartbeats flow a timeout later */
	can_error_frame(&e, CANE_ERROR_PASSIVE);
	servod_master_rx(&s->m, &e, s->now);
	run_ms(s, 1);
	assert_true(s->rec.flags & CH_SERVO_BUS_OFF);
	assert_true(until_flags(s, CH_SERVO_BUS_OFF, 0, 1000) > 340);
	assert_int_equal(s->m.n.error_frames, 3);
	/* garbage: other nodes, other functions, wrong lengths; logged at powers of two */
	size_t log0 = s->nlog;
	for (int i = 0; i < 100; i++) {
		struct can_frame g = { .can_id = (canid_t)(0x123 + i % 3), .len = 3 };
		if (i % 10 == 0)
			g = (struct can_frame){ .can_id = 0x701, .len = 2 }; /* heartbeat, bad length */
		if (i % 10 == 1)
			g = (struct can_frame){ .can_id = 0x182, .len = 6 }; /* another node's TPDO */
		servod_master_rx(&s->m, &g, s->now);
	}
	assert_int_equal(s->m.n.ignored, 100);
	int lines = 0;
	for (const char *p = s->log + log0; (p = strstr(p, "frame(s) ignored")); p++)
		lines++;
	assert_int_equal(lines, 7); /* 1, 2, 4, ..., 64 */
	run_ms(s, 10);
	assert_true(s->rec.flags & CH_SERVO_ENABLED);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_drive_stops_without_servod),
		cmocka_unit_test(test_fault_reset_policy),
		cmocka_unit_test(test_reset_that_does_not_clear),
		cmocka_unit_test(test_heartbeat_lost_and_back),
		cmocka_unit_test(test_drive_found_in_fault),
		cmocka_unit_test(test_bus_off_and_garbage),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
