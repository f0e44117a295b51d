/*
 * rig_can_fx.h - the fixture of test_rig_can (servod against rigsim's CiA
 * 402 drive) and test_rig_loadcell (loadcelld against its load cell): rigsim
 * with its CAN devices on a hub in the test's directory, servod and
 * loadcelld on it (stepperd when the carriage must move), all as processes
 * on a private bus instance; the test plays rtloop (cmd).
 *
 * Invariant: rc_teardown() (every case's cmocka teardown) stops whatever
 * the case started, so a failed case leaves no process behind.
 */
#ifndef RTRIG_TESTS_RIG_RIG_CAN_FX_H
#define RTRIG_TESTS_RIG_RIG_CAN_FX_H

#include <stdbool.h>
#include <stdint.h>

#include "shm/channels.h"
#include "tests/rig/rig_harness.h"

enum { RC_SIM, RC_SV, RC_LC, RC_SD, RC_NPROC };
extern struct rig_proc rc_procs[RC_NPROC];
extern bool rc_on[RC_NPROC];
extern struct bus_reader *rc_tr, *rc_sr, *rc_lr; /* truth, servo, loadcell */
extern struct bus_writer *rc_cw;                /* cmd */
extern uint32_t rc_tare_seq; /* cmd.tare_seq as the test (playing rtloop) counts it */

/* rig_setup(tag) and the hub's and the link's paths in its directory. */
void rc_setup(const char *tag);
/* One cmd record, as rtloop publishes it (feed, top-drive speed, tare_seq). */
void rc_cmd(double feed_m_s, double omega_rad_s);
/* Fails the test with every running process's log. */
void rc_fail_with_logs(const char *what);
/* rigsim with the CAN devices and the extra sets (NULL-terminated),
 * servod, loadcelld, and stepperd when with_stepper. */
void rc_rig_up(const char *const *sim_sets, bool with_stepper);
void rc_rig_down(void);
int rc_teardown(void **state);
/* Publishes cmd (feed, speed) at 1 kHz for ms (none when silent); *s and
 * *t get the latest servo and truth records; seen() is called on every
 * servo record when given. */
void rc_hold(double feed, double omega, int ms, bool silent, struct ch_servo_rec *s,
	     struct ch_truth_rec *t, void (*seen)(const struct ch_servo_rec *));

#endif
