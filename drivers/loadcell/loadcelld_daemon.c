/*
 * loadcelld_daemon.c - loadcelld's lifecycle and I/O loop (see
 * loadcelld_daemon.h).
 *
 * Ownership: one thread. struct lcd (writer, core, link, cmd reader, ring)
 * lives in static storage for the process's life. Completions enter only in
 * drain(); every record is published from publish(), right after
 * loadcelld_core built it, so what is on the bus is exactly what the core
 * decided (its unit tests hold here).
 *
 * Invariants
 *  - Requests in flight: at most one of the link's (see loadcelld_link.h)
 *    and one poll on the signalfd; the ring is torn down before the
 *    descriptors are closed.
 *  - A turn waits at most loadcelld.period_s (and less when a reopen is
 *    due), so the heartbeat, the silence check and the cmd channel are
 *    served at least every period whatever the bus does.
 *  - Each transition (port open, lost, failing; interface down, up again;
 *    first frame; tare started, done, rejected; over range and back;
 *    silent, frozen, live again; error state changes; the first garbage
 *    frame) is printed once on stderr and sent once as STATUS; every frame,
 *    error and garbage is counted (garbage: what passed the receive filter
 *    and is still not a sample, as on SocketCAN).
 */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "drivers/can/can_error.h"
#include "drivers/loadcell/loadcelld_cmd.h"
#include "drivers/loadcell/loadcelld_core.h"
#include "drivers/loadcell/loadcelld_daemon.h"
#include "drivers/loadcell/loadcelld_link.h"
#include "rtloop/rt_notify.h"
#include "rtloop/rt_proc.h"
#include "rtloop/rt_sig.h"
#include "shm/bus.h"
#include "shm/channels.h"

#define HEAP_RESERVE (256u << 10)
#define UD_SIGNAL 3u
#define RING_ENTRIES 8

struct lcd {
	const struct loadcelld_opts *o;
	struct bus_writer *w;
	struct lcd_core core;
	struct lcd_link link;
	struct lcd_cmd cmd;
	struct io_uring ring;
	bool ring_up;
	struct rt_notify notify;
	struct rt_proc proc;
	int sigfd;
	bool sig_inflight;
	int stop_signal;       /* the stop signal received, 0 while running */
	int64_t period_ns;
	uint64_t turns;        /* loop turns: the watchdog's progress count */
	uint64_t sigusr1;      /* tare requests by signal */
	bool ready;            /* READY=1 sent (the first frame arrived) */
	bool open_fail_said;   /* the current run of failed opens was reported */
	bool garbage_said;
	bool error_said;
	uint32_t error_bits_said; /* the error state last reported */
};

static struct lcd lcd;

static void publish(struct lcd *d)
{
	bus_writer_publish(d->w, &d->core.rec, bus_now_ns());
}

static const char *flags_text(uint32_t bits, char *buf, size_t n)
{
	buf[0] = '\0';
	size_t used = 0;
	for (uint32_t b = 1; b && b <= CANE_BUS_ERROR; b <<= 1)
		if (bits & b) {
			int k = snprintf(buf + used, n - used, "%s%s", used ? ", " : "",
					 can_error_name(b));
			if (k < 0 || (size_t)k >= n - used)
				break;
			used += (size_t)k;
		}
	if (!used)
		snprintf(buf, n, "no state bits");
	return buf;
}

/* The events of one core call: publish and log. */
static void on_events(struct lcd *d, unsigned ev, const struct can_frame *f, const char *why)
{
	struct lcd_core *c = &d->core;
	const struct loadcelld_params *p = d->o->p;
	if (ev & LCD_EV_RECORD)
		publish(d);
	if (ev & LCD_EV_TARE_STARTED)
		rt_notify_report(&d->notify, "tare: averaging the next %d samples (%s)", p->tare_samples, why);
	if (ev & LCD_EV_FIRST_FRAME) {
		char msg[1024];
		snprintf(msg, sizeof msg,
			 "first frame from COB-ID 0x%03X on %s: WOB %.3f N, TOB %.4f N*m (raw %d, %d)",
			 (unsigned)c->layout.cob_id, d->link.ifname, c->rec.wob_n, c->rec.tob_nm,
			 c->rec.raw_force, c->rec.raw_torque);
		fprintf(stderr, "loadcelld: %s\n", msg);
		if (!d->ready) {
			d->ready = true;
			rt_notify_ready(&d->notify, msg);
		}
	} else if (ev & LCD_EV_LIVE) {
		rt_notify_report(&d->notify, "frames live again at sample %u after %.3f s stale", c->rec.sample_counter,
		       (double)(c->rec.h.t_ns - c->watch.episode_start_ns) * 1e-9);
	}
	if (ev & LCD_EV_TARE_DONE)
		rt_notify_report(&d->notify, "tare done: offsets %.6f N, %.9f N*m (spread %.4g N, %.4g N*m over %d "
			  "samples)",
		       c->tare.off_force_n, c->tare.off_torque_nm, c->tare.last_std_force_n,
		       c->tare.last_std_torque_nm, p->tare_samples);
	if (ev & LCD_EV_TARE_REJECTED)
		rt_notify_report(&d->notify, "tare rejected: spread %.4g N (limit %g, loadcelld.tare_max_sigma_n), %.4g "
			  "N*m (limit %g, loadcelld.tare_max_sigma_nm) over %d samples: is something "
			  "touching the bit? %s offsets kept (%.6f N, %.9f N*m)",
		       c->tare.last_std_force_n, p->tare_max_sigma_n, c->tare.last_std_torque_nm,
		       p->tare_max_sigma_nm, p->tare_samples, c->tared ? "the previous" : "the zero",
		       c->tare.off_force_n, c->tare.off_torque_nm);
	if (ev & LCD_EV_OVER_BEGIN)
		rt_notify_report(&d->notify, "over range at sample %u: WOB %.3f N (limit +-%g N, loadcelld.wob_max_n), "
			  "TOB %.4f N*m (limit +-%g N*m, loadcelld.tob_max_nm); flagged until back in "
			  "range",
		       c->rec.sample_counter, c->rec.wob_n, p->wob_max_n, c->rec.tob_nm,
		       p->tob_max_nm);
	if (ev & LCD_EV_OVER_END)
		rt_notify_report(&d->notify, "back in range at sample %u: WOB %.3f N, TOB %.4f N*m",
		       c->rec.sample_counter, c->rec.wob_n, c->rec.tob_nm);
	if (ev & LCD_EV_SILENT)
		rt_notify_report(&d->notify, "no frame for %g s (loadcelld.stale_s) after sample %u: flagged stale",
		       p->stale_s, c->rec.sample_counter);
	if (ev & LCD_EV_FROZEN)
		rt_notify_report(&d->notify, "frozen sensor: the same reading (raw %d, %d) in %u frames over %.3f s "
			  "(loadcelld.stale_s %g): flagged stale while it lasts",
		       c->watch.run_force, c->watch.run_torque, c->watch.run_frames,
		       (double)(c->rec.h.t_ns - c->watch.run_start_ns) * 1e-9, p->stale_s);
	if ((ev & LCD_EV_GARBAGE) && !d->garbage_said) {
		d->garbage_said = true;
		rt_notify_report(&d->notify, "garbage: a frame of COB-ID 0x%03X with %u bytes, shorter than the layout "
			  "needs (counted; further garbage is counted, not logged)",
		       (unsigned)(f->can_id & CAN_SFF_MASK), (unsigned)f->len);
	}
	if ((ev & LCD_EV_ERROR_FRAME) && (!d->error_said || c->last_error_bits != d->error_bits_said)) {
		char names[256];
		d->error_said = true;
		d->error_bits_said = c->last_error_bits;
		rt_notify_report(&d->notify, "CAN error frame on %s: %s%s (error frames %llu, bus-off %llu, "
			  "error-passive %llu; the same state again is counted, not logged)",
		       d->link.ifname, flags_text(c->last_error_bits, names, sizeof names),
		       can_error_is_safety(c->last_error_bits)
			       ? " (a safety event: the channel flags BUS_OFF, rtloop trips on it)"
			       : "",
		       (unsigned long long)c->n.error_frames, (unsigned long long)c->n.bus_off,
		       (unsigned long long)c->n.error_passive);
	}
	if (ev & LCD_EV_BUS_OK)
		rt_notify_report(&d->notify, "CAN bus on %s usable again (%s): BUS_OFF cleared",
				 d->link.ifname,
				 (ev & LCD_EV_ERROR_FRAME) ? "the controller restarted or is error-active"
							   : "frames flowing a window after the last bus "
							     "error");
	if (ev & LCD_EV_CMD_BASELINE)
		rt_notify_report(&d->notify, "cmd channel: tare_seq %u taken as the baseline (epoch %u); each change "
			  "is a tare request",
		       c->cmd_tare_seq, c->cmd_epoch);
}

static void on_link_event(struct lcd *d, enum lcd_link_event ev)
{
	switch (ev) {
	case LCD_LINK_NONE:
		return;
	case LCD_LINK_OPENED:
		d->open_fail_said = false;
		rt_notify_report(&d->notify, "%s open (receive filter COB-ID 0x%03X; error frames pass)%s",
		       d->link.ifname, (unsigned)d->core.layout.cob_id,
		       d->link.opens > 1 ? ": reconnected" : "; waiting for the first frame");
		return;
	case LCD_LINK_OPEN_FAILED:
		if (d->open_fail_said)
			return;
		d->open_fail_said = true;
		rt_notify_report(&d->notify, "%s; retrying with back-off (%d ms doubling to %d ms), further failures "
			  "not reported until it opens (check loadcelld.interface)",
		       d->link.err, LCD_LINK_BACKOFF_MIN_MS, LCD_LINK_BACKOFF_MAX_MS);
		return;
	case LCD_LINK_DOWN:
		rt_notify_report(&d->notify, "CAN %s: interface down (ENETDOWN): the port stays open and "
			  "receives again once the interface is up (ip link set %s up); frames stop "
			  "meanwhile, staleness follows them",
		       d->link.ifname, d->link.ifname);
		return;
	case LCD_LINK_UP:
		rt_notify_report(&d->notify, "CAN %s: interface up again: frames after %.3f s down",
		       d->link.ifname, (double)(bus_now_ns() - d->link.down_since_ns) * 1e-9);
		return;
	case LCD_LINK_LOST:
		d->open_fail_said = false;
		rt_notify_report(&d->notify, "%s; reconnecting with back-off (%d ms doubling to %d ms); losses %llu",
		       d->link.err, LCD_LINK_BACKOFF_MIN_MS, LCD_LINK_BACKOFF_MAX_MS,
		       (unsigned long long)d->link.losses);
		return;
	}
}

/* Step 1. */
static int open_signals(struct lcd *d)
{
	d->sigfd = rt_sig_open_with("loadcelld", SIGUSR1);
	return d->sigfd < 0 ? -1 : 0;
}

/* Every pending signal; 0, or -1 on a read error. */
static int read_signals(struct lcd *d)
{
	int signo, rc;
	while ((rc = rt_sig_next(d->sigfd, &signo)) == 1) {
		if (signo == SIGUSR1) {
			d->sigusr1++;
			on_events(d, lcd_core_tare_request(&d->core), NULL, "requested by SIGUSR1");
		} else {
			d->stop_signal = signo;
		}
	}
	if (rc < 0)
		fprintf(stderr, "loadcelld: reading the signalfd: %s\n", strerror(errno));
	return rc < 0 ? -1 : 0;
}

/* Step 2; 0, or the exit status. */
static int check_kernel_can(const char *ifname)
{
	if (!strncmp(ifname, CAN_HUB_PREFIX, strlen(CAN_HUB_PREFIX)))
		return 0;
	int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
	if (fd < 0) {
		if (errno != EAFNOSUPPORT) /* something else: the port's open will say it */
			return 0;
		fprintf(stderr,
			"loadcelld: CAN interface %s: this kernel has no CAN sockets (%s): load the "
			"can and can_raw modules for a real adapter, or for the emulated rig set "
			"loadcelld.interface = hub:PATH (rigsim's hub)\n",
			ifname, strerror(errno));
		return 1;
	}
	if (close(fd) < 0) {
		fprintf(stderr, "loadcelld: closing the probe CAN socket: %s\n", strerror(errno));
		return 1;
	}
	return 0;
}

/* Step 3; 0, or the exit status. */
static int lock_memory(struct lcd *d)
{
	rt_proc_setup(&d->proc, HEAP_RESERVE);
	/* an I/O daemon: the cpu_dma_latency request is rtloop's business */
	rt_proc_release(&d->proc);
	return rt_proc_verdict(&d->proc, "loadcelld", "loadcelld.refuse_degraded",
			       d->o->p->refuse_degraded, false);
}

static int arm(struct lcd *d)
{
	int rc = lcd_link_arm(&d->link, &d->ring);
	if (rc < 0)
		return rc;
	if (!d->sig_inflight) {
		struct io_uring_sqe *sqe = io_uring_get_sqe(&d->ring);
		if (!sqe)
			return -EBUSY;
		io_uring_prep_poll_add(sqe, d->sigfd, POLLIN);
		io_uring_sqe_set_data64(sqe, UD_SIGNAL);
		d->sig_inflight = true;
	}
	return 0;
}

/* Every completion waiting; 0, or -1 (said). */
static int drain(struct lcd *d)
{
	struct io_uring_cqe *cqe;
	while (io_uring_peek_cqe(&d->ring, &cqe) == 0) {
		unsigned ud = (unsigned)io_uring_cqe_get_data64(cqe);
		int res = cqe->res;
		io_uring_cqe_seen(&d->ring, cqe);
		if (ud == UD_SIGNAL) {
			d->sig_inflight = false;
			if (res < 0) {
				fprintf(stderr, "loadcelld: polling the signalfd: %s\n",
					strerror(-res));
				return -1;
			}
			if (read_signals(d) < 0)
				return -1;
			continue;
		}
		if (ud != LCD_LINK_UD_RECV && ud != LCD_LINK_UD_POLL)
			continue; /* not ours (none are queued) */
		struct can_frame f;
		int64_t t_ns;
		enum lcd_link_event lev;
		int got = lcd_link_complete(&d->link, ud, res, &f, &t_ns, bus_now_ns(), &lev);
		on_link_event(d, lev);
		if (got == 1)
			on_events(d, lcd_core_frame(&d->core, &f, t_ns), &f, "");
		/* receive again at once: the socket may hold more frames */
		int rc = lcd_link_arm(&d->link, &d->ring);
		if (rc == 0)
			rc = io_uring_submit(&d->ring);
		if (rc < 0) {
			fprintf(stderr, "loadcelld: io_uring submit: %s\n", strerror(-rc));
			return -1;
		}
	}
	return 0;
}

static void serve_cmd(struct lcd *d, int64_t now)
{
	struct ch_cmd_rec rec;
	enum lcd_cmd_event cev;
	int have = lcd_cmd_poll(&d->cmd, now, &rec, &cev);
	if (cev == LCD_CMD_ATTACHED) {
		lcd_core_cmd_forget(&d->core);
		fprintf(stderr, "loadcelld: cmd channel attached (%s)\n", bus_reader_name(d->cmd.r));
	} else if (cev == LCD_CMD_REFUSED) {
		rt_notify_report(&d->notify, "cmd channel refused: %s (tare requests by SIGUSR1 only; retrying)",
		       d->cmd.err);
	}
	if (have) {
		char why[64];
		snprintf(why, sizeof why, "requested by cmd tare_seq %u", rec.tare_seq);
		on_events(d, lcd_core_cmd(&d->core, rec.h.epoch, rec.tare_seq), NULL, why);
	}
}

/* Step 6; the exit status. */
static int loop(struct lcd *d)
{
	for (;;) {
		int64_t now = bus_now_ns();
		on_link_event(d, lcd_link_service(&d->link, now));
		int rc = arm(d);
		if (rc < 0) {
			fprintf(stderr, "loadcelld: io_uring: no free entry (%s)\n", strerror(-rc));
			return 1;
		}
		int64_t wait_ns = d->period_ns;
		int64_t retry = lcd_link_retry_at(&d->link);
		if (retry != INT64_MAX && retry - now < wait_ns)
			wait_ns = retry - now > 0 ? retry - now : 0;
		struct __kernel_timespec kt = { .tv_sec = wait_ns / 1000000000,
						.tv_nsec = wait_ns % 1000000000 };
		struct io_uring_cqe *cqe;
		rc = io_uring_submit_and_wait_timeout(&d->ring, &cqe, 1, &kt, NULL);
		if (rc < 0 && rc != -ETIME && rc != -EINTR) {
			fprintf(stderr, "loadcelld: io_uring wait: %s\n", strerror(-rc));
			return 1;
		}
		if (drain(d) < 0)
			return 1;
		d->turns++;
		now = bus_now_ns();
		on_events(d, lcd_core_tick(&d->core, now), NULL, "");
		serve_cmd(d, now);
		bus_writer_heartbeat(d->w, now);
		rt_notify_tick(&d->notify, now, d->turns);
		if (d->stop_signal)
			return 0;
	}
}

static void summary(struct lcd *d, const char *what)
{
	const struct lcd_counters *n = &d->core.n;
	/* what the receive filter refused is not garbage: the kernel drops it
	 * unseen on SocketCAN, and the hub's port does as the kernel does */
	fprintf(stderr,
		"loadcelld: %s: frames %llu, garbage %llu (other identifiers %llu, too short "
		"%llu), error frames %llu (bus-off %llu, error-passive %llu), tares %llu done "
		"%llu rejected (SIGUSR1 %llu), over-range episodes %llu, silences %llu, freezes "
		"%llu, port opens %llu losses %llu, interface down %llu, receive times "
		"replaced %llu\n",
		what, (unsigned long long)n->frames,
		(unsigned long long)(n->other_frames + n->short_frames),
		(unsigned long long)n->other_frames, (unsigned long long)n->short_frames,
		(unsigned long long)n->error_frames, (unsigned long long)n->bus_off,
		(unsigned long long)n->error_passive, (unsigned long long)n->tares_done,
		(unsigned long long)n->tares_rejected, (unsigned long long)d->sigusr1,
		(unsigned long long)n->over_range_episodes, (unsigned long long)n->silent_episodes,
		(unsigned long long)n->frozen_episodes, (unsigned long long)d->link.opens,
		(unsigned long long)d->link.losses, (unsigned long long)d->link.downs,
		(unsigned long long)lcd_link_stamps_replaced(&d->link));
}

static void teardown(struct lcd *d)
{
	if (d->ring_up)
		io_uring_queue_exit(&d->ring); /* cancels what is in flight */
	lcd_link_close(&d->link);
	lcd_cmd_close(&d->cmd);
	if (d->w)
		bus_writer_close(d->w); /* the segment stays for its readers */
	if (d->sigfd >= 0 && close(d->sigfd) < 0)
		fprintf(stderr, "loadcelld: closing the signalfd: %s\n", strerror(errno));
}

static int run(struct lcd *d)
{
	const struct loadcelld_params *p = d->o->p;
	if (open_signals(d) < 0)
		return 1;
	int st = check_kernel_can(p->interface);
	if (st)
		return st;
	st = lock_memory(d);
	if (st)
		return st;
	struct bus_writer_opts wo = { .capacity = (uint32_t)p->capacity, .gid = d->o->bus_gid };
	d->w = bus_writer_open(d->o->instance, CH_LOADCELL, CH_TYPE_LOADCELL,
			       sizeof(struct ch_loadcell_rec), &wo);
	if (!d->w) {
		fprintf(stderr, "loadcelld: %s\n", bus_errmsg());
		return 1;
	}
	int rc = io_uring_queue_init(RING_ENTRIES, &d->ring, 0);
	if (rc < 0) {
		fprintf(stderr, "loadcelld: io_uring: %s (kernel without io_uring, or io_uring "
				"disabled by sysctl kernel.io_uring_disabled?)\n",
			strerror(-rc));
		return 1;
	}
	d->ring_up = true;
	on_events(d, lcd_core_init(&d->core, p, bus_now_ns()), NULL, "loadcelld.tare_at_start");
	struct can_filter flt;
	lcd_core_filter(&d->core.layout, &flt);
	lcd_link_init(&d->link, p->interface, &flt);
	lcd_cmd_init(&d->cmd, d->o->instance);
	rt_notify_report(&d->notify, "I/O loop running: %s, COB-ID 0x%03X, channel %s; waiting for the first frame",
	       p->interface, (unsigned)d->core.layout.cob_id, bus_writer_name(d->w));
	st = loop(d);
	if (st == 0) {
		char msg[64];
		snprintf(msg, sizeof msg, "stopping (%s)", strsignal(d->stop_signal));
		summary(d, msg);
		rt_notify_stopping(&d->notify, msg);
	} else {
		summary(d, "failed");
	}
	return st;
}

int loadcelld_daemon_run(const struct loadcelld_opts *o)
{
	struct lcd *d = &lcd;
	memset(d, 0, sizeof *d);
	d->o = o;
	d->sigfd = -1;
	d->period_ns = llround(o->p->period_s * 1e9);
	rt_notify_init(&d->notify, "loadcelld");
	d->notify.what = "I/O loop turn";
	int st = run(d);
	teardown(d);
	return st;
}
