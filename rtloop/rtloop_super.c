/*
 * rtloop_super.c - writer-death checks and the daemon's log lines (see
 * rtloop_super.h).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtloop/rtloop_chan.h"
#include "rtloop/rtloop_super.h"
#include "shm/channels.h"

void rtl_super_init(struct rtl_super *s, struct bus_reader *const r[CTL_CHAN_COUNT],
		    _Atomic uint32_t *dead_out, double period_s)
{
	memset(s, 0, sizeof *s);
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		s->r[ch] = r[ch];
	s->dead_out = dead_out;
	s->period_ns = llround(period_s * 1e9);
}

static void check_locks(struct rtl_super *s)
{
	uint32_t dead = 0;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		int alive = bus_reader_writer_alive(s->r[ch]);
		if (alive < 0) {
			if (!s->said_err[ch])
				fprintf(stderr, "rtloop: channel %s: %s (judged dead)\n",
					rtl_chan_channel((enum ctl_chan)ch), bus_errmsg());
			s->said_err[ch] = true;
		} else {
			s->said_err[ch] = false;
		}
		bool d = alive != 1;
		if (d && !s->said_replaced[ch] && bus_reader_replaced(s->r[ch])) {
			fprintf(stderr,
				"rtloop: channel %s: the segment was replaced (a writer of another "
				"layout or capacity): it stays dead for rtloop; restart rtloop to "
				"attach to the new one\n",
				rtl_chan_channel((enum ctl_chan)ch));
			s->said_replaced[ch] = true;
		}
		dead |= (uint32_t)d << ch;
	}
	uint32_t changed = dead ^ s->dead;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		if ((changed >> ch) & 1)
			fprintf(stderr, "rtloop: channel %s: writer %s (pid %d)\n",
				rtl_chan_channel((enum ctl_chan)ch),
				(dead >> ch) & 1 ? "gone" : "back", (int)bus_reader_writer_pid(s->r[ch]));
	s->dead = dead;
	/* relaxed: a word of its own (rtloop_chan.h) */
	atomic_store_explicit(s->dead_out, dead, memory_order_relaxed);
}

static void log_ctl(struct rtl_super *s, const struct ch_ctl_rec *r)
{
	if (!s->have_ctl) {
		s->have_ctl = true;
		s->trips_seen = r->trips;
		s->fresh_seen = r->chan_fresh;
		return;
	}
	if (r->trips != s->trips_seen) {
		fprintf(stderr, "rtloop: TRIP (%u since start) in cycle %llu: %s: %s\n", r->trips,
			(unsigned long long)r->cycle, ctl_cause_name((enum ctl_cause)r->cause),
			ctl_cause_text((enum ctl_cause)r->cause));
		s->trips_seen = r->trips;
	}
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		uint32_t was = (s->fresh_seen >> (2 * ch)) & 3u, is = (r->chan_fresh >> (2 * ch)) & 3u;
		if (was != is)
			fprintf(stderr, "rtloop: channel %s: %s -> %s\n",
				rtl_chan_channel((enum ctl_chan)ch), ctl_fresh_name((enum ctl_fresh)was),
				ctl_fresh_name((enum ctl_fresh)is));
	}
	s->fresh_seen = r->chan_fresh;
}

void rtl_super_tick(struct rtl_super *s, int64_t now_ns, struct bus_reader *ctl_r,
		    struct rt_thread *rt)
{
	if (now_ns >= s->next_ns) {
		s->next_ns = now_ns + s->period_ns;
		check_locks(s);
	}
	struct ch_ctl_rec r;
	if (bus_reader_latest(ctl_r, &r) == 1)
		log_ctl(s, &r);
	struct rt_status st;
	if (rt_thread_status(rt, &st) && st.overruns != s->overruns_seen &&
	    now_ns >= s->next_overrun_log_ns) {
		fprintf(stderr,
			"rtloop: %llu control periods overrun (%llu in all; worst wake-up latency %.1f "
			"us, worst compute %.1f us)\n",
			(unsigned long long)(st.overruns - s->overruns_seen),
			(unsigned long long)st.overruns, (double)st.max_latency_ns * 1e-3,
			(double)st.max_compute_ns * 1e-3);
		s->overruns_seen = st.overruns;
		s->next_overrun_log_ns = now_ns + 1000000000LL;
	}
}
