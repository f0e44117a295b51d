/*
 * rig_faults.c - test_rig_faults' rig (see rig_faults.h): its processes,
 * started and named, and rtloop driven through its control socket (set
 * points, mode requests retried while a channel is a moment stale, reset
 * retried while the cause persists) into the feedback run.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "rtloop/ctl_types.h"
#include "shm/channels.h"
#include "tests/rig/rig_faults.h"
#include "tests/rig/rig_harness.h"
#include "tests/testutil.h"

#define WOB_N 30.0

struct rig_proc rf_procs[NPROC];
const char *const rf_names[NPROC] = { "rigsim",    "xbeed",  "stepperd", "servod",
					  "loadcelld", "rtloop", "rtctl-record" };
const char *const rf_bins[NPROC] = { RIGSIM_BIN,    XBEED_BIN,  STEPPERD_BIN, SERVOD_BIN,
					 LOADCELLD_BIN, RTLOOP_BIN, RTCTL_BIN };
const char *const *rf_args[NPROC];
char rf_rtctl_ini[256], rf_rec_csv[256];
int rf_restarts[NPROC];

struct bus_reader *rf_truth, *rf_ctl;

void rf_fail_with_logs(const char *fmt, ...)
{
	char msg[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	rig_dump(rf_procs, NPROC);
	fail_msg("%s", msg);
}

void rf_start(int i)
{
	char name[48];
	if (rf_restarts[i])
		snprintf(name, sizeof name, "%s-%d", rf_names[i], rf_restarts[i] + 1);
	else
		snprintf(name, sizeof name, "%s", rf_names[i]);
	if (i == REC) {
		const char *argv[] = { RTCTL_BIN, "-c", rf_rtctl_ini, "record", rf_rec_csv, NULL };
		rig_spawn(&rf_procs[i], name, argv);
		return;
	}
	rig_start(&rf_procs[i], name, rf_bins[i], rf_args[i]);
}

static void request(const char *line, const char *want)
{
	char reply[2048];
	if (rig_request(rig_paths.socket, line, reply, sizeof reply) < 0)
		rf_fail_with_logs("\"%s\": rtloop's socket did not answer", line);
	if (strncmp(reply, want, strlen(want)) != 0)
		rf_fail_with_logs("\"%s\": expected \"%s...\", got \"%s\"", line, want, reply);
}

/* reset, retried while rtloop still sees the cause (its lock check runs
 * every rtloop.dead_check_s, so a writer back a moment ago may not be yet) */
void rf_reset(void)
{
	char reply[2048];
	for (int i = 0; i < 100; i++) {
		if (rig_request(rig_paths.socket, "reset", reply, sizeof reply) < 0)
			rf_fail_with_logs("reset: rtloop's socket did not answer");
		if (strncmp(reply, "ok", 2) == 0)
			return;
		if (!strstr(reply, "cause-persists"))
			break;
		tu_sleep_ms(20);
	}
	rf_fail_with_logs("reset refused: %s", reply);
}

struct ch_ctl_rec rf_latest_ctl(void)
{
	struct ch_ctl_rec c = { 0 };
	if (bus_reader_latest(rf_ctl, &c) != 1)
		rf_fail_with_logs("no ctl record");
	return c;
}

/* Waits for rtloop's socket (after a start or restart). */
void rf_wait_socket(void)
{
	char reply[2048];
	for (int i = 0; i < 1000; i++) {
		if (rig_request(rig_paths.socket, "status", reply, sizeof reply) == 0)
			return;
		tu_sleep_ms(10);
	}
	rf_fail_with_logs("rtloop's control socket never answered");
}

/* A mode request; a channel a moment stale (a driver just back, a host
 * stall) refuses it: retried, as an operator would, for up to 2 s. */
static void mode(const char *m)
{
	char line[64], reply[2048] = "";
	snprintf(line, sizeof line, "mode %s", m);
	for (int i = 0; i < 100; i++) {
		if (rig_request(rig_paths.socket, line, reply, sizeof reply) < 0)
			rf_fail_with_logs("%s: rtloop's socket did not answer", line);
		if (strncmp(reply, "ok", 2) == 0 || !strstr(reply, "channel-not-fresh"))
			break;
		if (i == 0)
			print_message("%s refused for now (%s): retrying\n", line, reply);
		tu_sleep_ms(20);
	}
	if (strncmp(reply, "ok", 2) != 0)
		rf_fail_with_logs("%s: %s", line, reply);
}

/* WOB control to WOB_N, then the feedback: the run the faults interrupt. */
void rf_feedback_run(void)
{
	/* (a restarted rtloop starts from the file's set points) */
	request("set top_rpm=100 wob_n=30", "ok");
	mode("wob");
	int settled = 0;
	for (int ms = 0; ms < 20000 && settled < 500; ms += 10) {
		tu_sleep_ms(10);
		struct ch_ctl_rec c = rf_latest_ctl();
		if (c.safety != CTL_SAFETY_OK)
			rf_fail_with_logs("rtloop tripped under WOB control (cause %u; carriage %.6f mm, "
				       "feed %.3g m/s, WOB %.3f N, mode %u)",
				       c.cause, c.pos_m * 1e3, c.feed_m_s, c.wob_n, c.mode);
		settled = fabs(c.wob_n - WOB_N) < 10 ? settled + 10 : 0;
	}
	if (settled < 500) {
		struct ch_ctl_rec c = rf_latest_ctl();
		struct ch_truth_rec t = { 0 };
		bus_reader_latest(rf_truth, &t);
		rf_fail_with_logs("the WOB did not settle within 10 N of %.0f N: rtloop's WOB %.2f N "
			       "(true %.2f N), mode %u, feed %.3g m/s, carriage %.4f mm (true %.4f mm)",
			       WOB_N, c.wob_n, t.wob_n, c.mode, c.feed_m_s, c.pos_m * 1e3,
			       t.carriage_m * 1e3);
	}
	mode("feedback");
	tu_sleep_ms(1000);
	struct ch_ctl_rec c = rf_latest_ctl();
	if (c.mode != CTL_MODE_FEEDBACK || c.safety != CTL_SAFETY_OK)
		rf_fail_with_logs("the feedback run did not hold (mode %u, safety %u, cause %u)",
			       c.mode, c.safety, c.cause);
}
