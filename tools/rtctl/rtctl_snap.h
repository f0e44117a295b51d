/*
 * rtctl_snap.h - one snapshot of the rig read from the bus for `rtctl
 * status`: every channel's liveness and its newest record.
 *
 * Invariants: readers are opened, read and closed within rtctl_snap_take()
 * (so a restarted or replaced writer is seen afresh at every refresh);
 * have[ch] says whether rec holds a record of that channel; a channel that
 * cannot be opened for another reason than "not there" keeps the bus's
 * message in err[ch].
 */
#ifndef RTRIG_TOOLS_RTCTL_RTCTL_SNAP_H
#define RTRIG_TOOLS_RTCTL_RTCTL_SNAP_H

#include "tools/rtctl/rtctl_chan.h"

struct rtctl_snap {
	int64_t t_ns;
	struct rtctl_liveness live[RC_COUNT];
	bool have[RC_COUNT];
	char err[RC_COUNT][160];
	struct ch_xbee_rec xbee;
	struct ch_servo_rec servo;
	struct ch_loadcell_rec loadcell;
	struct ch_stepper_rec stepper;
	struct ch_cmd_rec cmd;
	struct ch_ctl_rec ctl;
	struct ch_truth_rec truth;
};

void rtctl_snap_take(const struct rtctl *x, struct rtctl_snap *s);

/* True when the six channels of the rig proper (all but truth) are alive. */
bool rtctl_snap_all_alive(const struct rtctl_snap *s);

void rtctl_snap_print_text(const struct rtctl *x, const struct rtctl_snap *s, FILE *f);
void rtctl_snap_print_json(const struct rtctl *x, const struct rtctl_snap *s, FILE *f);

#endif
