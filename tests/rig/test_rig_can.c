/*
 * test_rig_can.c - servod against rigsim's CiA 402 drive on the hub rigsim
 * hosts, with loadcelld beside it, all as processes on a private bus
 * instance, the test playing rtloop (cmd; fixture: rig_can_fx.h; loadcelld
 * against the load cell: test_rig_loadcell.c):
 *   - servod brings the drive from switch-on-disabled to operation enabled
 *     and the top drive follows speed commands; a stale cmd ramps it down;
 *   - an injected drive fault (EMCY) is recovered by fault reset;
 *   - a drive that falls silent is detected (heartbeat lost) and recovered;
 *   - a bus-off error frame is reported;
 *   - garbage frames on the bus change nothing: both drivers keep working.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "drivers/servo/cia402.h"
#include "shm/channels.h"
#include "tests/rig/rig_can_fx.h"
#include "tests/rig/rig_harness.h"
#include "tests/testutil.h"

static void test_servod_brings_up_follows_and_ramps_down(void **state)
{
	(void)state;
	rc_rig_up(NULL, false);
	struct ch_servo_rec s = { 0 };
	struct ch_truth_rec t;
	int ms = 0;
	for (; ms < 10000 && s.cia402_state != CIA402_OPERATION_ENABLED; ms += 100)
		rc_hold(0, 0, 100, false, &s, &t, NULL);
	if (s.cia402_state != CIA402_OPERATION_ENABLED)
		rc_fail_with_logs("servod did not bring the drive to operation enabled in 10 s");
	print_message("drive operation enabled after %d ms (truth: drive state %u, NMT 0x%x)\n", ms,
		      t.drive_state, t.drive_nmt);
	assert_int_equal(t.drive_state, CIA402_OPERATION_ENABLED);
	rc_hold(0, 10.0, 2000, false, &s, &t, NULL);
	print_message("following 10 rad/s: servo %.3f rad/s (command %.3f), truth %.3f\n",
		      s.omega1_rad_s, s.omega1_cmd_rad_s, t.omega1_rad_s);
	assert_true(fabs(t.omega1_rad_s - 10.0) < 0.2);
	assert_true(fabs(s.omega1_rad_s - t.omega1_rad_s) < 0.1);
	assert_true(s.flags & CH_SERVO_ENABLED);
	rc_hold(0, 0, 300, true, &s, &t, NULL); /* cmd goes silent */
	assert_true(s.flags & CH_SERVO_CMD_STALE);
	rc_hold(0, 0, 1500, true, &s, &t, NULL);
	print_message("stale cmd: servo command %.3f rad/s, truth %.3f\n", s.omega1_cmd_rad_s,
		      t.omega1_rad_s);
	assert_true(fabs(t.omega1_rad_s) < 0.1);
	rc_rig_down();
}

static uint64_t flags_seen;
static uint16_t codes_seen;
static void note(const struct ch_servo_rec *r)
{
	flags_seen |= r->flags;
	if (r->error_code)
		codes_seen = r->error_code;
}

static void test_drive_fault_recovered_by_reset(void **state)
{
	(void)state;
	/* the fault 6 s after rigsim starts: time for servod's start-up rc_on a
	 * loaded machine (it takes 0.1-0.3 s here) */
	const char *sim[] = { "emulator.fault_drive_at_s=6", NULL };
	rc_rig_up(sim, false);
	struct ch_servo_rec s = { 0 };
	struct ch_truth_rec t;
	flags_seen = 0;
	codes_seen = 0;
	for (int ms = 0; ms < 4500 && s.cia402_state != CIA402_OPERATION_ENABLED; ms += 100)
		rc_hold(0, 5.0, 100, false, &s, &t, note);
	if (s.cia402_state != CIA402_OPERATION_ENABLED || (flags_seen & CH_SERVO_FAULT)) {
		print_message("servo record: state %u, flags 0x%x, statusword 0x%04x\n",
			      s.cia402_state, s.flags, s.statusword);
		rc_fail_with_logs("not operation enabled before the fault");
	}
	for (int ms = 0; ms < 8000 && !(flags_seen & CH_SERVO_FAULT); ms += 100)
		rc_hold(0, 5.0, 100, false, &s, &t, note);
	assert_true(flags_seen & CH_SERVO_FAULT);
	assert_int_equal(codes_seen, 0x2310);
	int ms = 0;
	for (; ms < 8000 && s.cia402_state != CIA402_OPERATION_ENABLED; ms += 100)
		rc_hold(0, 5.0, 100, false, &s, &t, NULL);
	print_message("fault 0x%04x seen (EMCY %llu), operation enabled again after %d ms more\n",
		      codes_seen, (unsigned long long)s.emcy_count, ms);
	if (s.cia402_state != CIA402_OPERATION_ENABLED)
		rc_fail_with_logs("servod did not recover the drive by fault reset");
	assert_true(s.emcy_count >= 1);
	rc_hold(0, 5.0, 1500, false, &s, &t, NULL);
	assert_true(fabs(t.omega1_rad_s - 5.0) < 0.2);
	rc_rig_down();
}

static void test_silent_drive_and_bus_off(void **state)
{
	(void)state;
	const char *sim[] = { "emulator.fault_heartbeat_at_s=5", "emulator.fault_heartbeat_for_s=1.5",
			      "emulator.fault_bus_off_at_s=9", NULL };
	rc_rig_up(sim, false);
	struct ch_servo_rec s = { 0 };
	struct ch_truth_rec t;
	flags_seen = 0;
	for (int ms = 0; ms < 4000 && s.cia402_state != CIA402_OPERATION_ENABLED; ms += 100)
		rc_hold(0, 2.0, 100, false, &s, &t, note);
	if (s.cia402_state != CIA402_OPERATION_ENABLED || (flags_seen & CH_SERVO_HEARTBEAT_LOST))
		rc_fail_with_logs("not operation enabled (or already lost) before the silence");
	for (int ms = 0; ms < 8000 && !(flags_seen & CH_SERVO_HEARTBEAT_LOST); ms += 100)
		rc_hold(0, 2.0, 100, false, &s, &t, note);
	assert_true(flags_seen & CH_SERVO_HEARTBEAT_LOST);
	int ms = 0;
	for (; ms < 8000 && (s.flags & CH_SERVO_HEARTBEAT_LOST || s.cia402_state !=
							   CIA402_OPERATION_ENABLED); ms += 100)
		rc_hold(0, 2.0, 100, false, &s, &t, note);
	print_message("heartbeat lost and back; operation enabled again %d ms after the heartbeat "
		      "window\n", ms);
	if (s.flags & CH_SERVO_HEARTBEAT_LOST)
		rc_fail_with_logs("the heartbeat loss did not clear");
	for (int w = 0; w < 8000 && !(flags_seen & CH_SERVO_BUS_OFF); w += 100)
		rc_hold(0, 2.0, 100, false, &s, &t, note);
	assert_true(flags_seen & CH_SERVO_BUS_OFF);
	rc_rig_down();
}

static void test_garbage_changes_nothing(void **state)
{
	(void)state;
	const char *sim[] = { "emulator.fault_can_garbage_hz=2000", NULL };
	rc_rig_up(sim, false);
	struct ch_servo_rec s = { 0 };
	struct ch_truth_rec t;
	rc_hold(0, 3.0, 4000, false, &s, &t, NULL);
	print_message("with %llu garbage frames: drive state %u, truth %.3f rad/s\n",
		      (unsigned long long)t.can_garbage, s.cia402_state, t.omega1_rad_s);
	assert_true(t.can_garbage > 4000);
	assert_int_equal(s.cia402_state, CIA402_OPERATION_ENABLED);
	assert_true(fabs(t.omega1_rad_s - 3.0) < 0.2);
	struct ch_loadcell_rec l;
	assert_int_equal(bus_reader_latest(rc_lr, &l), 1);
	assert_true(bus_now_ns() - l.h.t_ns < 100000000);
	assert_false(l.flags & CH_LOADCELL_STALE);
	assert_true(rig_alive(&rc_procs[RC_SV]) && rig_alive(&rc_procs[RC_LC]));
	rc_rig_down();
}

int main(void)
{
	tu_filter_from_env();
	rc_setup("rigcan");
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_servod_brings_up_follows_and_ramps_down, rc_teardown),
		cmocka_unit_test_teardown(test_drive_fault_recovered_by_reset, rc_teardown),
		cmocka_unit_test_teardown(test_silent_drive_and_bus_off, rc_teardown),
		cmocka_unit_test_teardown(test_garbage_changes_nothing, rc_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
