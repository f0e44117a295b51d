/*
 * test_rig_faults.c - the emulated rig in closed loop, broken on purpose.
 *
 * The whole rig runs (rigsim, xbeed, stepperd, servod, loadcelld, rtloop)
 * in the down-hole feedback mode with the field telemetry, and `rtctl
 * record` records every channel through all of it. Then, in turn:
 *  - each driver is killed with SIGKILL: rtloop trips to the safe state
 *    within the channel's staleness window (measured from the kill to the
 *    first `cmd` record in a safe state) with the channel's DEAD cause; the
 *    driver restarted rejoins under a bumped epoch while nothing else
 *    restarts; after `reset` the feedback run resumes;
 *  - rtloop is killed: stepperd stops the feed and servod ramps the top
 *    drive down on their own, which rigsim's ground truth shows (the
 *    carriage stops, omega1 reaches 0); rtloop restarted (epoch bumped)
 *    takes the rig back;
 *  - each driver, then rtloop, is stopped with SIGSTOP (a hung process):
 *    rtloop trips with the channel's STALE cause, not DEAD, and `rtctl
 *    status` calls it stale, not dead; SIGCONT brings it back under the same
 *    epoch and after `reset` the run resumes. A hung rtloop is stopped
 *    around by the drivers like a dead one, and after SIGCONT it trips on
 *    its own stall instead of driving the rig on from where it was.
 * At the end the recording has lost no record (every channel's sequence
 * numbers run without a hole) and its gap and restart notes name only the
 * channels of a process that was down, each within the time it was down.
 *
 * The staleness windows are 0.1 s (not the files' 13 ms): on this shared
 * 2-core VM threads have been seen to wake 10-12 ms late, and the subject
 * here is the rig's handling of faults, not the host's hiccups.
 *
 * This file is the run and its configuration; the rig, the faults and the
 * recording's check are the kit in rig_faults.h.
 */
#include <errno.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "shm/channels.h"
#include "tests/rig/rig_faults.h"
#include "tests/rig/rig_harness.h"
#include "tests/testutil.h"

static void test_faults_in_a_feedback_run(void **state)
{
	(void)state;
	rig_start(&rf_procs[SIM], "rigsim", rf_bins[SIM], rf_args[SIM]);
	rf_truth = rig_attach(CH_TRUTH, CH_TYPE_TRUTH, sizeof(struct ch_truth_rec), BUS_FROM_HEAD,
			   5000);
	for (int i = XB; i <= RTL; i++)
		rf_start(i);
	rf_ctl = rig_attach(CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec), BUS_FROM_HEAD, 15000);
	rf_wait_socket();
	if (rig_wait_ready(15000) < 0)
		rf_fail_with_logs("the rig did not come up");
	rf_start(REC);
	tu_sleep_ms(500);
	rf_feedback_run();

	const int drivers[] = { XB, SV, LC, SD };
	for (size_t k = 0; k < 4; k++)
		rf_break_driver(drivers[k], SIGKILL);
	rf_break_rtloop(SIGKILL);
	for (size_t k = 0; k < 4; k++)
		rf_break_driver(drivers[k], SIGSTOP);
	rf_break_rtloop(SIGSTOP);

	/* the recorder ends its file on SIGINT (as on Ctrl-C) */
	tu_sleep_ms(500);
	if (kill(rf_procs[REC].pid, SIGINT) < 0)
		fail_msg("kill rtctl: %s", strerror(errno));
	int st = rig_wait(&rf_procs[REC], 10000);
	if (st != 0)
		rf_fail_with_logs("rtctl record exited %d", st);
	char *log = rig_log(&rf_procs[REC]);
	print_message("rtctl record: %s", strstr(log, "rtctl record:") ? strstr(log, "rtctl record:")
								     : log);
	const char *end = strstr(log, "rtctl record:");
	assert_non_null(end);
	/* "(lost N)" for every channel: all zero */
	for (const char *p = end; (p = strstr(p, "(lost ")); p += 6)
		assert_int_equal(strtol(p + 6, NULL, 10), 0);
	free(log);
	rf_check_recording();

	int rc = rig_stop(&rf_procs[RTL], 20000);
	if (rc != 0)
		rf_fail_with_logs("rtloop did not exit 0 on SIGTERM");
	for (int i = XB; i < RTL; i++)
		if (rig_stop(&rf_procs[i], 5000) != 0)
			rf_fail_with_logs("%s did not exit 0", rf_names[i]);
	assert_int_equal(rig_stop(&rf_procs[SIM], 5000), 0);
	bus_reader_close(rf_truth);
	bus_reader_close(rf_ctl);
}

int main(void)
{
	tu_filter_from_env();
	rig_setup("rigfault");

	/* rtctl has no --set: its own file names the instance, the socket
	 * and the windows (every other key at its default) */
	snprintf(rf_rtctl_ini, sizeof rf_rtctl_ini, "%s/rtctl.ini", rig_dir);
	snprintf(rf_rec_csv, sizeof rf_rec_csv, "%s/recording.csv", rig_dir);
	FILE *f = fopen(rf_rtctl_ini, "w");
	assert_non_null(f);
	fprintf(f,
		"[bus]\ninstance = %s\n[rtloop]\nsocket_path = %s\nstale_margin_s = %.3f\n"
		"xbee_stale_s = %.3f\nservo_stale_s = %.3f\nloadcell_stale_s = %.3f\n"
		"stepper_stale_s = %.3f\n",
		rig_inst, rig_paths.socket, WINDOW_S, WINDOW_S, WINDOW_S, WINDOW_S, WINDOW_S);
	assert_int_equal(fclose(f), 0);

	static const char *const sim[] = { "--set", "telemetry.hold=true", "--set",
					   "telemetry.delay=direct", NULL };
	/* xbeed's no-data limit, loadcelld's frame watch, the drivers' cmd
	 * staleness and rtloop's stall trip widened with the windows, to 0.1 s */
	static const char *const xb[] = { "--set", "xbeed.no_data_s=0.1", NULL };
	static const char *const sd[] = { "--set", "stepperd.gpio=virtual", "--set",
					  "stepperd.cmd_stale_s=0.1", NULL };
	static const char *const sv[] = { "--set", "servod.cmd_stale_s=0.1", NULL };
	static const char *const lc[] = { "--set", "loadcelld.stale_s=0.1", NULL };
	/* the field telemetry (T = 0.25 s hold, t_d = 0.5172 s) and rigtune's
	 * design for it (`rigtune -c config/sim.ini --set telemetry.hold=true
	 * --set telemetry.delay=direct`, as make demo runs it) */
	static const char *const rt[] = { "--set", "telemetry.hold=true",
					  "--set", "telemetry.delay=direct",
					  "--set", "control.feedback_k_n_s2_per_rad=-1.561868006",
					  "--set", "control.feedback_zc_per_s=-6.058969823",
					  "--set", "rtloop.xbee_stale_s=0.1",
					  "--set", "rtloop.servo_stale_s=0.1",
					  "--set", "rtloop.loadcell_stale_s=0.1",
					  "--set", "rtloop.stepper_stale_s=0.1",
					  "--set", "stepperd.cmd_stale_s=0.1",
					  "--set", "servod.cmd_stale_s=0.1",
					  "--set", "safety.stall_trip_s=0.1",
					  NULL };
	rf_args[SIM] = sim;
	rf_args[XB] = xb;
	rf_args[SD] = sd;
	rf_args[SV] = sv;
	rf_args[LC] = lc;
	rf_args[RTL] = rt;
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_faults_in_a_feedback_run),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
