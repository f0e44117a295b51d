/*
 * rtloop_chan.c - attaching to the device channels and sampling them once
 * per cycle (see rtloop_chan.h for the freshness rule).
 */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "rtloop/rtloop_chan.h"

static const char *const names[CTL_CHAN_COUNT] = {
	[CTL_CHAN_XBEE] = CH_XBEE,
	[CTL_CHAN_SERVO] = CH_SERVO,
	[CTL_CHAN_LOADCELL] = CH_LOADCELL,
	[CTL_CHAN_STEPPER] = CH_STEPPER,
};
static const uint32_t types[CTL_CHAN_COUNT] = {
	[CTL_CHAN_XBEE] = CH_TYPE_XBEE,
	[CTL_CHAN_SERVO] = CH_TYPE_SERVO,
	[CTL_CHAN_LOADCELL] = CH_TYPE_LOADCELL,
	[CTL_CHAN_STEPPER] = CH_TYPE_STEPPER,
};
static const uint32_t sizes[CTL_CHAN_COUNT] = {
	[CTL_CHAN_XBEE] = sizeof(struct ch_xbee_rec),
	[CTL_CHAN_SERVO] = sizeof(struct ch_servo_rec),
	[CTL_CHAN_LOADCELL] = sizeof(struct ch_loadcell_rec),
	[CTL_CHAN_STEPPER] = sizeof(struct ch_stepper_rec),
};
static const char *const drivers[CTL_CHAN_COUNT] = {
	[CTL_CHAN_XBEE] = "xbeed",
	[CTL_CHAN_SERVO] = "servod",
	[CTL_CHAN_LOADCELL] = "loadcelld",
	[CTL_CHAN_STEPPER] = "stepperd",
};

const char *rtl_chan_channel(enum ctl_chan ch)
{
	return names[ch];
}

uint32_t rtl_chan_type(enum ctl_chan ch)
{
	return types[ch];
}

uint32_t rtl_chan_size(enum ctl_chan ch)
{
	return sizes[ch];
}

void rtl_chan_close(struct bus_reader *r[CTL_CHAN_COUNT])
{
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		bus_reader_close(r[ch]);
		r[ch] = NULL;
	}
}

int rtl_chan_attach(struct bus_reader *out[CTL_CHAN_COUNT], const char *instance,
		    double timeout_s, int stop_fd, char err[CFG_ERR_MAX])
{
	bool stopped = false;
	char why[CTL_CHAN_COUNT][160];
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		out[ch] = NULL;
	struct timespec t0;
	clock_gettime(CLOCK_MONOTONIC, &t0); /* cannot fail for this clock */
	bool said = false;
	for (;;) {
		int missing = 0;
		for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
			if (out[ch])
				continue;
			out[ch] = bus_reader_open(instance, names[ch], types[ch], sizes[ch],
						  BUS_FROM_HEAD);
			if (out[ch])
				continue;
			int e = errno;
			if (e != ENOENT && e != EAGAIN) { /* wrong layout, permissions: no use waiting */
				snprintf(err, CFG_ERR_MAX, "device channel %s: %s", names[ch],
					 bus_errmsg());
				rtl_chan_close(out);
				return -1;
			}
			snprintf(why[ch], sizeof why[ch], "%s (%s)", names[ch],
				 e == ENOENT ? drivers[ch] : "still initialising");
			missing++;
		}
		if (!missing)
			return 0;
		struct timespec now;
		clock_gettime(CLOCK_MONOTONIC, &now);
		double waited = (double)(now.tv_sec - t0.tv_sec) + 1e-9 * (double)(now.tv_nsec - t0.tv_nsec);
		if (waited >= timeout_s || stopped) {
			size_t len = (size_t)snprintf(err, CFG_ERR_MAX,
						      stopped ? "stopped after %.1f s of waiting for:"
							      : "gave up after %.1f s, no writer for:",
						      waited);
			for (int ch = 0; ch < CTL_CHAN_COUNT && len < CFG_ERR_MAX; ch++)
				if (!out[ch])
					len += (size_t)snprintf(err + len, CFG_ERR_MAX - len, " %s",
								why[ch]);
			if (len < CFG_ERR_MAX && stopped)
				snprintf(err + len, CFG_ERR_MAX - len,
					 " on bus instance \"%s\"; nothing was started", instance);
			else if (len < CFG_ERR_MAX)
				snprintf(err + len, CFG_ERR_MAX - len,
					 " on bus instance \"%s\": start those drivers (or rigsim), "
					 "check bus.instance, or raise rtloop.attach_timeout_s",
					 instance);
			rtl_chan_close(out);
			return stopped ? 1 : -1;
		}
		if (!said) {
			fprintf(stderr, "rtloop: waiting up to %.1f s for the device channels:",
				timeout_s);
			for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
				if (!out[ch])
					fprintf(stderr, " %s", why[ch]);
			fprintf(stderr, "\n");
			said = true;
		}
		/* 10 ms between tries, ended early by stop_fd becoming readable */
		struct pollfd pfd = { .fd = stop_fd, .events = POLLIN };
		int pr = poll(&pfd, stop_fd >= 0 ? 1 : 0, 10);
		if (pr < 0 && errno != EINTR) {
			snprintf(err, CFG_ERR_MAX, "poll: %s", strerror(errno));
			rtl_chan_close(out);
			return -1;
		}
		stopped = pr > 0;
	}
}

enum ctl_fresh rtl_fresh(bool dead, bool have_record, bool driver_stale, int64_t heartbeat_ns,
			 int64_t now_ns, int64_t window_ns)
{
	if (dead)
		return CTL_DEAD;
	if (!have_record || driver_stale || now_ns - heartbeat_ns > window_ns)
		return CTL_STALE;
	return CTL_FRESH;
}

void rtl_chan_sample(struct rtl_chans *c, int64_t now_ns, struct ctl_inputs *in)
{
	/* relaxed: the word carries no other data (rtloop_chan.h) */
	uint32_t dead = atomic_load_explicit(&c->dead, memory_order_relaxed);
	void *const rec[CTL_CHAN_COUNT] = { &c->xbee, &c->servo, &c->loadcell, &c->stepper };
	/* heartbeats before records: each record read is the one its
	 * heartbeat speaks for or newer (shm/bus.h) */
	int64_t hb_ns[CTL_CHAN_COUNT];
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		hb_ns[ch] = bus_reader_heartbeat_ns(c->r[ch]);
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		if (bus_reader_latest(c->r[ch], rec[ch]) == 1)
			c->have[ch] = true;
	const bool drv_stale[CTL_CHAN_COUNT] = {
		[CTL_CHAN_XBEE] = c->xbee.link_state != 0,
		[CTL_CHAN_SERVO] = (c->servo.flags & (CH_SERVO_HEARTBEAT_LOST | CH_SERVO_BUS_OFF)) != 0,
		[CTL_CHAN_LOADCELL] =
			(c->loadcell.flags & (CH_LOADCELL_STALE | CH_LOADCELL_BUS_OFF)) != 0,
		[CTL_CHAN_STEPPER] = false,
	};
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		in->chan[ch] = rtl_fresh((dead >> ch) & 1, c->have[ch], drv_stale[ch], hb_ns[ch],
					 now_ns, c->window_ns[ch]);
	in->t_ns = now_ns;
	in->omega1_rad_s = c->servo.omega1_rad_s;
	in->omega2_rad_s = c->xbee.omega2_rad_s;
	in->domega2_rad_s2 = c->xbee.domega2_rad_s2;
	in->omega2_count = c->xbee.sample_counter;
	in->wob_n = c->loadcell.wob_n;
	in->tob_nm = c->loadcell.tob_nm;
	in->pos_m = c->stepper.pos_m;
	in->limit_lower = (c->stepper.limits & CH_LIMIT_LOWER) != 0;
	in->limit_upper = (c->stepper.limits & CH_LIMIT_UPPER) != 0;
}
