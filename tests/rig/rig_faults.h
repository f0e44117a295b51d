/*
 * rig_faults.h - the kit of test_rig_faults (the emulated rig in closed
 * loop, broken on purpose; see test_rig_faults.c for what it asserts): the
 * whole rig as a table of processes (rigsim, the four drivers, rtloop and
 * `rtctl record`), rtloop driven through its control socket into the
 * feedback run (rig_faults.c); a driver or rtloop killed or hung and
 * brought back, the trip, the rest and the recovery checked on the way
 * (rig_faults_break.c); and the recording judged against when each process
 * was down (rig_faults_rec.c).
 *
 * Invariants: every failure of the kit prints every child's log first
 * (rf_fail_with_logs); a process brought back by rf_break_driver() or
 * rf_break_rtloop() is noted as down from the break to its return
 * (rf_note_down), which is all rf_check_recording() accepts a gap or a
 * restart note for.
 */
#ifndef RTRIG_TESTS_RIG_FAULTS_H
#define RTRIG_TESTS_RIG_FAULTS_H

#include <stdint.h>

#include "shm/bus.h"
#include "shm/channels.h"
#include "tests/rig/rig_harness.h"

/* The channels' staleness windows (and the drivers' and rtloop's other
 * watches) as the test sets them: 0.1 s, not the files' 13 ms. */
#define WINDOW_S 0.1
#define WINDOW_NS 100000000LL

/* The processes, in the order they are started (REC: `rtctl record`). */
enum { SIM, XB, SD, SV, LC, RTL, REC, NPROC };
extern struct rig_proc rf_procs[NPROC];
extern const char *const rf_names[NPROC];
extern const char *const rf_bins[NPROC];
extern const char *const *rf_args[NPROC]; /* the --set pairs of each (not REC) */
extern int rf_restarts[NPROC];            /* how often each was restarted */
/* rtctl's own file (instance, socket, windows) and the recording it writes */
extern char rf_rtctl_ini[256], rf_rec_csv[256];
/* rigsim's truth and rtloop's ctl channel, attached by the test */
extern struct bus_reader *rf_truth, *rf_ctl;

/* Prints every child's log, then fails the test with the message. */
void rf_fail_with_logs(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Starts process i (its restarts named "<name>-2", ...). */
void rf_start(int i);

/* rtloop's newest ctl record (fails without one). */
struct ch_ctl_rec rf_latest_ctl(void);

/* `reset`, retried while rtloop still sees the cause. */
void rf_reset(void);

/* Waits for rtloop's socket (after a start or restart). */
void rf_wait_socket(void);

/* WOB control to 30 N, then the feedback: the run the faults interrupt;
 * fails on a trip, a WOB that does not settle or a feedback that does not
 * hold. */
void rf_feedback_run(void);

/* SIGKILL (or SIGSTOP) driver i (XB, SD, SV, LC) in the feedback run; the
 * trip (cause, bound), rtctl's word for the channel, the rig at rest, the
 * driver back (epoch), the trip latched until reset, the run resumed. */
void rf_break_driver(int i, int sig);

/* SIGKILL (or SIGSTOP) rtloop in the feedback run: the drivers stop the
 * rig on their own; rtloop back (epoch; after SIGSTOP its stall trip), the
 * run resumed. */
void rf_break_rtloop(int sig);

/* Notes process proc down from from_ns to to_ns (CLOCK_MONOTONIC). */
void rf_note_down(int proc, int64_t from_ns, int64_t to_ns);

/* The recording: no hole in any channel's sequence; gap and restart notes
 * only where a writer was down, within the time it was down, and one for
 * each of its channels every time it was. */
void rf_check_recording(void);

#endif
