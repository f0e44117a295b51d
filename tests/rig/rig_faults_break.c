/*
 * rig_faults_break.c - test_rig_faults' faults (see rig_faults.h): a
 * driver or rtloop killed (SIGKILL) or hung (SIGSTOP) in the feedback run,
 * and everything checked from the break to the resumed run: the first
 * safe cmd record (its cause, within the bound), rtctl status's word for
 * the channel, the rig at rest (or stopped by the drivers on their own
 * without rtloop), the process back under the epoch it should have, the
 * trip latched until reset.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rtloop/ctl_types.h"
#include "shm/channels.h"
#include "tests/rig/rig_faults.h"
#include "tests/rig/rig_harness.h"
#include "tests/testutil.h"

/* a trip on a dead writer: rtloop's lock check (rtloop.dead_check_s,
 * 20 ms) finds it; bounded by the window, as the issue asks */
#define DEAD_BOUND_NS WINDOW_NS
/* a trip on a hung writer: its heartbeat must age past the window first;
 * the bound adds the lock-check period and two cycles of slack */
#define STALE_BOUND_NS (WINDOW_NS + 25000000LL)

/* The channel each process writes that rtloop reads (cmd for rtloop). */
static const struct {
	const char *name;
	uint32_t type, size;
	enum ctl_cause dead, stale;
} chan_of[NPROC] = {
	[XB] = { CH_XBEE, CH_TYPE_XBEE, sizeof(struct ch_xbee_rec), CTL_CAUSE_DEAD_XBEE,
		 CTL_CAUSE_STALE_XBEE },
	[SD] = { CH_STEPPER, CH_TYPE_STEPPER, sizeof(struct ch_stepper_rec),
		 CTL_CAUSE_DEAD_STEPPER, CTL_CAUSE_STALE_STEPPER },
	[SV] = { CH_SERVO, CH_TYPE_SERVO, sizeof(struct ch_servo_rec), CTL_CAUSE_DEAD_SERVO,
		 CTL_CAUSE_STALE_SERVO },
	[LC] = { CH_LOADCELL, CH_TYPE_LOADCELL, sizeof(struct ch_loadcell_rec),
		 CTL_CAUSE_DEAD_LOADCELL, CTL_CAUSE_STALE_LOADCELL },
	[RTL] = { CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec), CTL_CAUSE_NONE,
		  CTL_CAUSE_NONE },
};

/* The first cmd record in a safe state after now (reader from the head):
 * its time, and its cause. */
static int64_t first_safe_cmd(struct bus_reader *cr, uint32_t *cause)
{
	struct ch_cmd_rec r;
	uint64_t lost;
	for (int ms = 0; ms < 3000; ms++) {
		int rc;
		while ((rc = bus_reader_next(cr, &r, &lost)) == 1)
			if (r.safety != CTL_SAFETY_OK) {
				*cause = r.cause;
				return r.h.t_ns;
			}
		if (rc < 0)
			rf_fail_with_logs("cmd: %s", bus_errmsg());
		tu_sleep_ms(1);
	}
	rf_fail_with_logs("no cmd record in a safe state within 3 s");
	return 0;
}

static void wait_at_rest(void)
{
	for (int ms = 0; ms < 15000; ms += 10) {
		if (rf_latest_ctl().safety == CTL_SAFETY_TRIPPED)
			return;
		tu_sleep_ms(10);
	}
	rf_fail_with_logs("the trip sequence did not bring the rig to rest within 15 s");
}

/* The epoch of the channel's newest record (every record starts with its
 * head; the buffer holds the largest of them). */
static uint32_t chan_epoch(struct bus_reader *r)
{
	union {
		struct bus_rec_head h;
		struct ch_truth_rec truth;
		struct ch_ctl_rec ctl;
	} buf;
	if (bus_reader_latest(r, &buf) != 1)
		rf_fail_with_logs("no record to read the epoch from");
	return buf.h.epoch;
}

/* rtctl status --json: the state rtctl gives the channel ("stale", ...). */
static bool status_says(const char *chan, const char *state)
{
	char cmd[600], want[96];
	snprintf(cmd, sizeof cmd, "%s -c %s status --json 2>&1", RTCTL_BIN, rf_rtctl_ini);
	snprintf(want, sizeof want, "\"%s\":{\"state\":\"%s\"", chan, state);
	FILE *p = popen(cmd, "r");
	assert_non_null(p);
	char out[8192];
	size_t n = fread(out, 1, sizeof out - 1, p);
	out[n] = 0;
	pclose(p);
	return strstr(out, want) != NULL;
}

/* Process i, broken by sig, back: restarted after a SIGKILL (reaped: it
 * died of it), continued after a SIGSTOP; every other process still the
 * one started. The time it came back. */
static int64_t bring_back(int i, int sig)
{
	for (int j = 0; j <= RTL; j++)
		if (j != i && !rig_alive(&rf_procs[j]))
			rf_fail_with_logs("%s died while %s was down", rf_names[j], rf_names[i]);
	const int64_t t_back = bus_now_ns();
	if (sig == SIGKILL) {
		assert_int_equal(rig_wait(&rf_procs[i], 2000), 128 + SIGKILL);
		rf_restarts[i]++;
		rf_start(i);
	} else if (kill(rf_procs[i].pid, SIGCONT) < 0) {
		fail_msg("kill -CONT %s: %s", rf_names[i], strerror(errno));
	}
	return t_back;
}

/* SIGKILL (or SIGSTOP) a driver in the feedback run; the trip, the
 * recovery, the resumed run. */
void rf_break_driver(int i, int sig)
{
	struct bus_reader *ch =
		rig_attach(chan_of[i].name, chan_of[i].type, chan_of[i].size, BUS_FROM_HEAD, 1000);
	const uint32_t epoch0 = chan_epoch(ch);
	struct bus_reader *cr = rig_attach(CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec),
					   BUS_FROM_HEAD, 1000);
	const int64_t t_break = bus_now_ns();
	if (kill(rf_procs[i].pid, sig) < 0)
		fail_msg("kill %s: %s", rf_names[i], strerror(errno));
	uint32_t cause = 0;
	const int64_t t_safe = first_safe_cmd(cr, &cause);
	const double dt_ms = (double)(t_safe - t_break) * 1e-6;
	const enum ctl_cause want = sig == SIGKILL ? chan_of[i].dead : chan_of[i].stale;
	print_message("%s %s: first safe cmd after %.1f ms (bound %.0f ms), cause %u (want %u)\n",
		      sig == SIGKILL ? "SIGKILL" : "SIGSTOP", rf_names[i], dt_ms,
		      (double)(sig == SIGKILL ? DEAD_BOUND_NS : STALE_BOUND_NS) * 1e-6, cause, want);
	if (cause != want)
		rf_fail_with_logs("%s: trip cause %u, expected %u", rf_names[i], cause, want);
	if (t_safe - t_break > (sig == SIGKILL ? DEAD_BOUND_NS : STALE_BOUND_NS))
		rf_fail_with_logs("%s: the trip took %.1f ms", rf_names[i], dt_ms);
	/* told apart: a hung writer is stale, a dead one dead */
	tu_sleep_ms(150); /* past rtctl's window */
	if (!status_says(chan_of[i].name, sig == SIGKILL ? "dead" : "stale"))
		rf_fail_with_logs("rtctl status does not call %s %s", chan_of[i].name,
			       sig == SIGKILL ? "dead" : "stale");
	wait_at_rest();
	/* and truly at rest: with servod down the drive stopped on its own
	 * (it watches servod's heartbeat: servod.drive_consumer_ms) */
	struct ch_truth_rec rest;
	for (int waited = 0; waited < 3000; waited += 10) {
		assert_int_equal(bus_reader_latest(rf_truth, &rest), 1);
		if (fabs(rest.omega1_rad_s) < 0.5)
			break;
		tu_sleep_ms(10);
	}
	print_message("%s down, the rig at rest: true omega1 %.3f rad/s\n", rf_names[i],
		      rest.omega1_rad_s);
	if (fabs(rest.omega1_rad_s) >= 0.5)
		rf_fail_with_logs("the top drive still turns at %.2f rad/s with %s down",
			       rest.omega1_rad_s, rf_names[i]);
	const int64_t t_back = bring_back(i, sig);
	/* its channel again: a record of the new epoch (or, after SIGCONT, a
	 * heartbeat within the window) */
	for (int ms = 0; ms < 15000; ms += 10) {
		if (sig == SIGKILL ? chan_epoch(ch) != epoch0
				   : !bus_reader_stale(ch, bus_now_ns(), WINDOW_NS))
			break;
		tu_sleep_ms(10);
	}
	if (rig_wait_ready(15000) < 0)
		rf_fail_with_logs("the rig did not come back after %s", rf_names[i]);
	const uint32_t epoch1 = chan_epoch(ch);
	print_message("%s back: epoch %u -> %u\n", rf_names[i], epoch0, epoch1);
	if (sig == SIGKILL ? epoch1 != epoch0 + 1 : epoch1 != epoch0)
		rf_fail_with_logs("%s: epoch %u -> %u after %s", chan_of[i].name, epoch0, epoch1,
			       sig == SIGKILL ? "a restart" : "SIGCONT");
	rf_note_down(i, t_break, t_back);
	if (i == SD) {
		/* the restarted stepperd continued the position: it is the true one */
		struct ch_stepper_rec sr;
		struct ch_truth_rec t;
		assert_int_equal(bus_reader_latest(ch, &sr), 1);
		assert_int_equal(bus_reader_latest(rf_truth, &t), 1);
		print_message("stepperd back at %" PRId64 " microsteps, the carriage at %" PRId64 "\n",
			      sr.pos_steps, t.carriage_steps);
		if (llabs(sr.pos_steps - t.carriage_steps) > 4)
			rf_fail_with_logs("stepperd's position after its restart is not the carriage's");
	}
	/* still latched until the operator resets */
	struct ch_ctl_rec c = rf_latest_ctl();
	if (c.safety != CTL_SAFETY_TRIPPED || c.cause != want)
		rf_fail_with_logs("the trip did not stay latched (safety %u, cause %u)", c.safety,
			       c.cause);
	rf_reset();
	rf_feedback_run();
	bus_reader_close(ch);
	bus_reader_close(cr);
}

/* The truth until the carriage has not moved for 0.3 s and the top drive
 * is at rest; returns the time that took, from t0. */
static double wait_rig_stopped(int64_t t0, double *carriage_mm)
{
	struct ch_truth_rec t;
	int64_t last_steps = INT64_MIN, still_since = 0;
	for (int ms = 0; ms < 10000; ms += 5) {
		tu_sleep_ms(5);
		if (bus_reader_latest(rf_truth, &t) != 1)
			continue;
		if (t.carriage_steps != last_steps) {
			last_steps = t.carriage_steps;
			still_since = t.h.t_ns;
		}
		if (t.h.t_ns - still_since > 300000000LL && fabs(t.omega1_rad_s) < 0.1) {
			*carriage_mm = t.carriage_m * 1e3;
			return (double)(still_since - t0) * 1e-9;
		}
	}
	rf_fail_with_logs("the rig did not stop without rtloop (omega1 %.3f rad/s)", t.omega1_rad_s);
	return 0;
}

void rf_break_rtloop(int sig)
{
	struct bus_reader *cr = rig_attach(CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec),
					   BUS_FROM_HEAD, 1000);
	const uint32_t epoch0 = chan_epoch(cr);
	struct ch_truth_rec t0;
	assert_int_equal(bus_reader_latest(rf_truth, &t0), 1);
	const int64_t t_break = bus_now_ns();
	if (kill(rf_procs[RTL].pid, sig) < 0)
		fail_msg("kill rtloop: %s", strerror(errno));
	double carriage_mm = 0;
	const double stop_s = wait_rig_stopped(t_break, &carriage_mm);
	print_message("%s rtloop: the feed stopped %.3f s after (omega1 was %.2f rad/s, now at "
		      "rest; carriage %.4f mm)\n",
		      sig == SIGKILL ? "SIGKILL" : "SIGSTOP", stop_s, t0.omega1_rad_s, carriage_mm);
	/* the drivers' cmd staleness (50 ms) and their ramps, generously */
	assert_true(stop_s < 1.0);
	struct bus_reader *sr = rig_attach(CH_STEPPER, CH_TYPE_STEPPER,
					   sizeof(struct ch_stepper_rec), BUS_FROM_HEAD, 1000);
	struct bus_reader *vr = rig_attach(CH_SERVO, CH_TYPE_SERVO, sizeof(struct ch_servo_rec),
					   BUS_FROM_HEAD, 1000);
	struct ch_stepper_rec s;
	struct ch_servo_rec v;
	assert_int_equal(bus_reader_latest(sr, &s), 1);
	assert_int_equal(bus_reader_latest(vr, &v), 1);
	assert_true(s.feed_m_s == 0);
	assert_true(v.flags & CH_SERVO_CMD_STALE);
	const int64_t t_back = bring_back(RTL, sig);
	rf_wait_socket();
	if (sig == SIGSTOP) {
		/* it must not drive on from where it stood: its own stall trips it */
		tu_sleep_ms(100);
		struct ch_ctl_rec c = rf_latest_ctl();
		print_message("rtloop after SIGCONT: mode %u, safety %u, cause %u\n", c.mode,
			      c.safety, c.cause);
		if (c.safety == CTL_SAFETY_OK)
			rf_fail_with_logs("rtloop resumed commanding after a %.1f s stall",
				       (double)(t_back - t_break) * 1e-9);
		assert_int_equal(c.cause, CTL_CAUSE_STALL);
		wait_at_rest();
		rf_reset();
	}
	rf_note_down(RTL, t_break, t_back);
	const uint32_t epoch1 = chan_epoch(cr);
	print_message("rtloop back: cmd epoch %u -> %u\n", epoch0, epoch1);
	assert_int_equal(epoch1, sig == SIGKILL ? epoch0 + 1 : epoch0);
	if (rig_wait_ready(15000) < 0)
		rf_fail_with_logs("the rig did not come back after rtloop");
	rf_feedback_run();
	bus_reader_close(cr);
	bus_reader_close(sr);
	bus_reader_close(vr);
}
