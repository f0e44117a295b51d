/*
 * rtctl_snap.c - taking a snapshot of the bus (see rtctl_snap.h).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "tools/rtctl/rtctl_snap.h"

static void *rec_of(struct rtctl_snap *s, enum rtctl_ch ch)
{
	switch (ch) {
	case RC_XBEE: return &s->xbee;
	case RC_SERVO: return &s->servo;
	case RC_LOADCELL: return &s->loadcell;
	case RC_STEPPER: return &s->stepper;
	case RC_CMD: return &s->cmd;
	case RC_CTL: return &s->ctl;
	case RC_TRUTH: return &s->truth;
	case RC_COUNT: break;
	}
	return NULL;
}

void rtctl_snap_take(const struct rtctl *x, struct rtctl_snap *s)
{
	memset(s, 0, sizeof *s);
	for (int ch = 0; ch < RC_COUNT; ch++) {
		struct bus_reader *r = rtctl_chan_open(x, (enum rtctl_ch)ch, BUS_FROM_HEAD);
		if (!r && errno != ENOENT)
			snprintf(s->err[ch], sizeof s->err[ch], "%s", bus_errmsg());
		if (r)
			s->have[ch] = bus_reader_latest(r, rec_of(s, (enum rtctl_ch)ch)) == 1;
		s->live[ch] = rtctl_judge(r, bus_now_ns(), x->window_ns[ch]);
		if (r)
			bus_reader_close(r);
	}
	s->t_ns = bus_now_ns();
}

bool rtctl_snap_all_alive(const struct rtctl_snap *s)
{
	for (int ch = 0; ch < RC_TRUTH; ch++)
		if (s->live[ch].state != RL_ALIVE)
			return false;
	return true;
}
