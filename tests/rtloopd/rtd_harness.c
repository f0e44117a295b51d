/*
 * rtd_harness.c - device channels, bench model and rtloop's records (see
 * rtd_harness.h); the child process and the socket are in rtd_proc.c.
 */
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "tests/rtloopd/rtd_harness.h"
#include "tests/testutil.h"

static const char *const chan_names[CTL_CHAN_COUNT] = { CH_XBEE, CH_SERVO, CH_LOADCELL,
							 CH_STEPPER };
static const uint32_t chan_types[CTL_CHAN_COUNT] = { CH_TYPE_XBEE, CH_TYPE_SERVO, CH_TYPE_LOADCELL,
						      CH_TYPE_STEPPER };
static const uint32_t chan_sizes[CTL_CHAN_COUNT] = {
	sizeof(struct ch_xbee_rec), sizeof(struct ch_servo_rec), sizeof(struct ch_loadcell_rec),
	sizeof(struct ch_stepper_rec)
};

void rtd_assert_near(double got, double want, double tol, const char *expr, const char *file,
		     int line)
{
	if (got == want || fabs(got - want) <= tol)
		return;
	print_error("%s = %.12g, expected %.12g within %g\n", expr, got, want, tol);
	_fail(file, line);
}

void rtd_realtime(int prio)
{
	struct sched_param sp = { .sched_priority = prio };
	if (sched_setscheduler(0, SCHED_FIFO, &sp) < 0 && errno != EPERM)
		fprintf(stderr, "rtd: sched_setscheduler: %s\n", strerror(errno));
}

double rtd_time_s(const struct rtd *h)
{
	return (double)h->k * (double)h->period_ns * 1e-9;
}

static void publish(struct rtd *h, int64_t now)
{
	if (h->xbee_div < 1)
		h->xbee_div = 10;
	if (h->k % (uint64_t)h->xbee_div == 0) {
		double f = 0, df = 0;
		if (h->downhole)
			h->downhole(rtd_time_s(h), &f, &df);
		h->omega2_rad_s = h->omega1_rad_s + f;
		h->domega2_rad_s2 = df;
		h->xbee_count++;
		if (h->w[CTL_CHAN_XBEE] && !h->silent[CTL_CHAN_XBEE]) {
			struct ch_xbee_rec x = { .h.t_ns = now, .omega2_rad_s = h->omega2_rad_s,
						 .domega2_rad_s2 = h->domega2_rad_s2,
						 .sample_counter = h->xbee_count,
						 .rssi_dbm = CH_RSSI_NONE, .frame_type = 0x90 };
			bus_writer_publish(h->w[CTL_CHAN_XBEE], &x, now);
		}
	} else if (h->w[CTL_CHAN_XBEE] && !h->silent[CTL_CHAN_XBEE]) {
		bus_writer_heartbeat(h->w[CTL_CHAN_XBEE], now);
	}
	double wob = h->k_ax_n_m * fmax(0.0, h->pos_m - h->rock_m);
	if (h->w[CTL_CHAN_SERVO] && !h->silent[CTL_CHAN_SERVO]) {
		struct ch_servo_rec s = { .h.t_ns = now, .omega1_rad_s = h->omega1_rad_s,
					  .omega1_cmd_rad_s = h->cmd.omega_cmd_rad_s,
					  .flags = CH_SERVO_ENABLED | h->flags[CTL_CHAN_SERVO] };
		bus_writer_publish(h->w[CTL_CHAN_SERVO], &s, now);
	}
	if (h->w[CTL_CHAN_LOADCELL] && !h->silent[CTL_CHAN_LOADCELL]) {
		struct ch_loadcell_rec l = { .h.t_ns = now, .wob_n = wob, .tob_nm = h->tob_per_n * wob,
					     .sample_counter = (uint32_t)h->k,
					     .flags = CH_LOADCELL_TARED | h->flags[CTL_CHAN_LOADCELL] };
		bus_writer_publish(h->w[CTL_CHAN_LOADCELL], &l, now);
	}
	if (h->w[CTL_CHAN_STEPPER] && !h->silent[CTL_CHAN_STEPPER]) {
		struct ch_stepper_rec st = {
			.h.t_ns = now, .pos_m = h->pos_m, .feed_m_s = h->cmd.feed_m_s,
			.feed_cmd_m_s = h->cmd.feed_m_s,
			.limits = (h->limit_lower ? CH_LIMIT_LOWER : 0u) |
				  (h->limit_upper ? CH_LIMIT_UPPER : 0u),
		};
		bus_writer_publish(h->w[CTL_CHAN_STEPPER], &st, now);
	}
}

void rtd_channels(struct rtd *h, const char *tag, double pos_m, double rock_m, gid_t chan_gid)
{
	struct bus_writer_opts o = { .capacity = 0, .gid = chan_gid };
	memset(h, 0, sizeof *h);
	h->pid = -1;
	h->err_fd = h->sock_fd = -1;
	h->exit_status = -1;
	snprintf(h->inst, sizeof h->inst, "%s", tu_instance(tag));
	const char *own[] = { CH_CMD, CH_CTL };
	for (int i = 0; i < 2; i++)
		tu_cleanup_channel(h->inst, own[i]);
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		tu_cleanup_channel(h->inst, chan_names[ch]);
		h->w[ch] = bus_writer_open(h->inst, chan_names[ch], chan_types[ch], chan_sizes[ch], &o);
		if (!h->w[ch])
			fail_msg("rtd: %s", bus_errmsg());
	}
	h->period_ns = 1000000;
	h->pos_m = pos_m;
	h->rock_m = rock_m;
	h->k_ax_n_m = 1e6;
	h->tob_per_n = 1e-3;
	h->xbee_div = 10;
	h->t0_ns = bus_now_ns();
	h->next_ns = h->t0_ns;
	publish(h, h->t0_ns);
}

static void read_outputs(struct rtd *h)
{
	if (!h->cmd_r)
		h->cmd_r = bus_reader_open(h->inst, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec),
					   BUS_FROM_HEAD);
	if (!h->ctl_r)
		h->ctl_r = bus_reader_open(h->inst, CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec),
					   BUS_FROM_OLDEST);
	if (h->cmd_r)
		(void)bus_reader_latest(h->cmd_r, &h->cmd); /* 0: none yet, keep the last */
	if (!h->ctl_r)
		return;
	struct ch_ctl_rec r;
	uint64_t lost;
	while (bus_reader_next(h->ctl_r, &r, &lost) == 1) {
		h->ctl_lost += lost;
		h->ctl = r;
		h->nctl++;
		if (h->on_ctl)
			h->on_ctl(h, &r, h->on_ctl_arg);
	}
	if (h->ctl_lost)
		fail_msg("rtd: %llu ctl records lost (the harness fell behind)",
			 (unsigned long long)h->ctl_lost);
}

void rtd_step(struct rtd *h)
{
	h->next_ns += h->period_ns;
	struct timespec ts = { .tv_sec = h->next_ns / 1000000000LL,
			       .tv_nsec = h->next_ns % 1000000000LL };
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
	}
	int64_t now = bus_now_ns();
	if (now - h->next_ns > 50 * h->period_ns)
		h->next_ns = now; /* stalled (debugger, overload): no catch-up burst */
	/* the bench integrates over the time that really passed, as the
	 * controller does, so a late step changes nothing but the sampling */
	double dt = h->last_ns ? (double)(now - h->last_ns) * 1e-9 : (double)h->period_ns * 1e-9;
	if (dt > 0.05)
		dt = 0.05;
	h->last_ns = now;
	read_outputs(h);
	double w_cmd = h->cmd.omega_cmd_rad_s;
	h->omega1_rad_s = h->servo_tau_s > 0
				  ? h->omega1_rad_s + (w_cmd - h->omega1_rad_s) * dt / h->servo_tau_s
				  : w_cmd;
	h->pos_m += h->cmd.feed_m_s * dt;
	if (h->k_ax_n_m * (h->pos_m - h->rock_m) > 1.0)
		h->rock_m += h->rock_rate_m_s * dt;
	h->k++;
	publish(h, now);
	rtd_collect_stderr(h);
}

void rtd_run(struct rtd *h, double seconds)
{
	uint64_t n = (uint64_t)llround(seconds * 1e9 / (double)h->period_ns);
	for (uint64_t i = 0; i < n; i++)
		rtd_step(h);
}

bool rtd_until(struct rtd *h, bool (*pred)(const struct rtd *h), double timeout_s)
{
	uint64_t n = (uint64_t)llround(timeout_s * 1e9 / (double)h->period_ns);
	for (uint64_t i = 0; i < n; i++) {
		if (pred(h))
			return true;
		rtd_step(h);
	}
	return pred(h);
}

void rtd_close_channel(struct rtd *h, enum ctl_chan ch)
{
	bus_writer_close(h->w[ch]);
	h->w[ch] = NULL;
}

void rtd_close_all(struct rtd *h)
{
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		rtd_close_channel(h, (enum ctl_chan)ch);
	bus_reader_close(h->cmd_r);
	bus_reader_close(h->ctl_r);
	h->cmd_r = h->ctl_r = NULL;
}
