/*
 * rtloop_daemon.c - the controller process's lifecycle and main loop (see
 * rtloop_daemon.h for the order of things and the exit statuses).
 *
 * Ownership: struct rtl_rt (channels' reader handles, the controller, the
 * cmd/ctl writers, the cycle's scratch) belongs to the control thread from
 * rt_thread_start() until rt_thread_join(); the main thread touches it only
 * before and after. They share the mailbox (rtloop_mbox.h), the dead mask
 * (rtloop_chan.h) and the runtime's status (rt_thread.h), each lock-free.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rtloop/rtloop_chan.h"
#include "rtloop/rtloop_cmds.h"
#include "rtloop/rtloop_core.h"
#include "rtloop/rtloop_daemon.h"
#include "rtloop/rt_notify.h"
#include "rtloop/rt_sig.h"
#include "rtloop/rtloop_super.h"
#include "rtloop/sock_server.h"

#define HEAP_RESERVE (4u << 20)
#define READY_WAIT_NS (5 * 1000000000LL)

struct rtl_rt {
	struct rtl_chans chans;
	struct rtl_core core;
};

struct daemon {
	struct rtl_config *cfg;
	struct rt_proc proc;
	int sigfd;
	struct rtl_rt *rt;
	struct rtl_mbox *mbox;
	struct bus_reader *mine[CTL_CHAN_COUNT];
	struct bus_reader *ctl_r;
	struct rt_thread *th;
	struct sock_server *srv;
	struct rtl_cmds *cmds;
	struct rt_notify notify;
	struct rtl_super super;
	struct cfg_schema schemas[RTL_NSCHEMAS];
	size_t nschemas;
	bool stopping, idle_posted;
	int64_t stop_deadline_ns;
};

static void cycle(void *arg, const struct rt_tick *tick)
{
	struct rtl_rt *rt = arg;
	struct ctl_inputs in;
	rtl_chan_sample(&rt->chans, tick->wake_ns, &in);
	rtl_core_step(&rt->core, tick, &in);
}

static int on_line(void *arg, struct sock_client *c, const char *line, size_t len)
{
	struct daemon *d = arg;
	static char reply[RTL_REPLY_MAX];
	int client = (int)(c - d->srv->c);
	if (rtl_cmds_line(d->cmds, client, line, len, rt_now_ns(), reply) == 1)
		return 1;
	sock_client_reply(d->srv, c, reply);
	return 0;
}

static void answer(void *arg, int client, const char *reply)
{
	struct daemon *d = arg;
	sock_client_reply(d->srv, &d->srv->c[client], reply);
}

static void *alloc_touched(size_t n)
{
	void *p = aligned_alloc(64, (n + 63) & ~(size_t)63);
	if (p)
		memset(p, 0, n); /* every page faulted in now */
	return p;
}

static int block_signals(struct daemon *d)
{
	d->sigfd = rt_sig_open("rtloop");
	return d->sigfd < 0 ? -1 : 0;
}

/* Step 3 of rtloop_daemon.h; 0, or the exit status. */
static int realtime_checks(struct daemon *d)
{
	const struct rtloop_params *p = &d->cfg->off.rtl.rt;
	char why[RT_ERR_MAX];
	if (p->refuse_degraded && rt_probe_fifo(p->priority, why) < 0) {
		fprintf(stderr, "rtloop: refusing to run degraded (rtloop.refuse_degraded): %s\n", why);
		return 2;
	}
	rt_proc_setup(&d->proc, HEAP_RESERVE);
	return rt_proc_verdict(&d->proc, "rtloop", "rtloop.refuse_degraded", p->refuse_degraded, true);
}

/* Step 4; 0, 1 when a signal stopped the wait for the device channels (a
 * stop, not a failure), or -1 (message printed). */
static int open_bus(struct daemon *d)
{
	struct rtl_config *c = d->cfg;
	char err[CFG_ERR_MAX];
	d->rt = alloc_touched(sizeof *d->rt);
	d->mbox = alloc_touched(sizeof *d->mbox);
	d->cmds = alloc_touched(sizeof *d->cmds);
	d->srv = alloc_touched(sizeof *d->srv);
	if (!d->rt || !d->mbox || !d->cmds || !d->srv) {
		fprintf(stderr, "rtloop: out of memory\n");
		return -1;
	}
	sock_server_init(d->srv); /* teardown() may close it before start() opens it */
	rtl_mbox_init(d->mbox);
	struct rtl_chans *ch = &d->rt->chans;
	int at = rtl_chan_attach(ch->r, c->off.rtl.bus.instance, c->off.rtl.rt.attach_timeout_s,
				 d->sigfd, err);
	if (at == 0 && rtl_chan_attach(d->mine, c->off.rtl.bus.instance, 0, -1, err) != 0)
		at = -1;
	if (at != 0) {
		fprintf(stderr, "rtloop: %s\n", err);
		return at; /* 1: stopped while waiting, not a failure */
	}
	memcpy(ch->window_ns, c->window_ns, sizeof ch->window_ns);
	atomic_init(&ch->dead, 0);
	struct rtl_core *k = &d->rt->core;
	struct bus_writer_opts cmd_o = { .capacity = (uint32_t)c->off.rtl.bus.cmd_capacity, .gid = c->bus_gid };
	struct bus_writer_opts ctl_o = { .capacity = (uint32_t)c->off.rtl.bus.ctl_capacity, .gid = c->bus_gid };
	k->cmd_w = bus_writer_open(c->off.rtl.bus.instance, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec), &cmd_o);
	k->ctl_w = k->cmd_w ? bus_writer_open(c->off.rtl.bus.instance, CH_CTL, CH_TYPE_CTL,
					      sizeof(struct ch_ctl_rec), &ctl_o)
			    : NULL;
	if (!k->ctl_w) {
		fprintf(stderr, "rtloop: %s\n", bus_errmsg());
		return -1;
	}
	const double period_s = c->off.ctl.control.period_s;
	fprintf(stderr, "rtloop: rings: cmd %d records, ctl %d records (%.2f s, %.2f s at the control period)\n",
		c->off.rtl.bus.cmd_capacity, c->off.rtl.bus.ctl_capacity,
		c->off.rtl.bus.cmd_capacity * period_s, c->off.rtl.bus.ctl_capacity * period_s);
	d->ctl_r = bus_reader_open(c->off.rtl.bus.instance, CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec),
				   BUS_FROM_HEAD);
	if (!d->ctl_r) {
		fprintf(stderr, "rtloop: %s\n", bus_errmsg());
		return -1;
	}
	const char *why;
	k->ctl = ctl_controller_new(&c->off.ctl, &why);
	if (!k->ctl) {
		fprintf(stderr, "rtloop: controller: %s\n", why);
		return -1;
	}
	k->mbox = d->mbox;
	k->rt_flags = (d->proc.mem_locked ? CH_RT_MEMLOCK : 0) | (d->proc.dma_held ? CH_RT_DMA : 0);
	rtl_super_init(&d->super, d->mine, &ch->dead, c->off.rtl.rt.dead_check_s);
	return 0;
}

/* Step 5; 0, -1 (runtime failure) or 2 (refused degraded). */
static int start(struct daemon *d)
{
	struct rtl_config *c = d->cfg;
	char err[RT_ERR_MAX > SOCK_ERR_MAX ? RT_ERR_MAX : SOCK_ERR_MAX];
	if (sock_server_open(d->srv, c->off.rtl.rt.socket_path, c->off.rtl.rt.socket_mode, c->socket_gid,
			     c->off.rtl.rt.socket_group, on_line, d, err) < 0) {
		fprintf(stderr, "rtloop: control socket: %s\n", err);
		return -1;
	}
	struct rt_thread_opts o = {
		.name = "rtloop-cycle",
		.period_ns = llround(c->off.ctl.control.period_s * 1e9),
		.priority = c->off.rtl.rt.priority,
		.cpu = c->off.rtl.rt.cpu,
		.refuse_degraded = c->off.rtl.rt.refuse_degraded,
		.stack_bytes = (size_t)c->off.rtl.rt.stack_kib * 1024,
		.cycle = cycle,
		.arg = d->rt,
	};
	d->th = rt_thread_start(&o, err);
	if (!d->th) {
		fprintf(stderr, "rtloop: %s\n", err);
		return c->off.rtl.rt.refuse_degraded ? 2 : -1;
	}
	const char *why;
	if (rt_thread_degraded(d->th, &why))
		fprintf(stderr,
			"rtloop: WARNING: running DEGRADED (SCHED_OTHER, wake-up latency unbounded): "
			"%s. Set rtloop.refuse_degraded = true to refuse instead.\n",
			why);
	rtl_cmds_init(d->cmds, d->mbox, &c->off.ctl, d->schemas, d->nschemas, d->ctl_r, d->th,
		      c->off.rtl.rt.request_timeout_s);
	struct rt_status st = { 0 };
	for (int64_t t0 = rt_now_ns(); rt_now_ns() - t0 < READY_WAIT_NS;) {
		if (rt_thread_status(d->th, &st) && st.cycles > 0)
			break;
		(void)usleep(1000); /* EINTR only shortens the wait */
	}
	if (st.cycles == 0) {
		fprintf(stderr, "rtloop: the control thread did not complete a cycle within 5 s\n");
		return -1;
	}
	char status[256];
	snprintf(status, sizeof status, "running: period %g s, %s priority %d, socket %s",
		 c->off.ctl.control.period_s, rt_thread_degraded(d->th, NULL) ? "DEGRADED" : "SCHED_FIFO",
		 c->off.rtl.rt.priority, c->off.rtl.rt.socket_path);
	rt_notify_ready(&d->notify, status);
	fprintf(stderr, "rtloop: %s, bus instance %s\n", status, c->off.rtl.bus.instance);
	return 0;
}

/* Reads the signalfd: true when a stop was asked. *again: a second one. */
static void read_signals(struct daemon *d, bool *stop, bool *again)
{
	int n = rt_sig_read(d->sigfd);
	if (n > 1 || (n > 0 && (d->stopping || *stop)))
		*again = true;
	if (n > 0)
		*stop = true;
}

static bool at_rest(struct daemon *d, struct ch_ctl_rec *r)
{
	return bus_reader_latest(d->ctl_r, r) == 1 && r->mode == CTL_MODE_IDLE &&
	       r->feed_m_s == 0 && r->omega_cmd_rad_s == 0;
}

/* Step 6 and 7; the exit status. */
static int main_loop(struct daemon *d)
{
	struct pollfd pfd[2 + SOCK_MAX_CLIENTS];
	int64_t tick_ns = llround(d->cfg->off.rtl.rt.dead_check_s * 1e9);
	if (tick_ns > 10000000)
		tick_ns = 10000000;
	for (;;) {
		pfd[0] = (struct pollfd){ .fd = d->sigfd, .events = POLLIN };
		size_t n = 1 + sock_server_pollfds(d->srv, pfd + 1);
		int timeout_ms = rtl_cmds_busy(d->cmds) || d->stopping ? 1 : (int)(tick_ns / 1000000);
		if (poll(pfd, n, timeout_ms) < 0 && errno != EINTR) {
			fprintf(stderr, "rtloop: poll: %s\n", strerror(errno));
			return 1;
		}
		int64_t now = rt_now_ns();
		bool stop = false, again = false;
		if (pfd[0].revents & POLLIN)
			read_signals(d, &stop, &again);
		if (again) {
			fprintf(stderr, "rtloop: second signal: stopping without waiting for rest\n");
			return 1;
		}
		if (stop && !d->stopping) {
			fprintf(stderr, "rtloop: stop requested: commanding idle (feed 0, top drive "
				"ramped down)\n");
			rt_notify_stopping(&d->notify, "stopping: commanding idle");
			d->stopping = d->cmds->stopping = true;
			d->stop_deadline_ns = now + llround(d->cfg->off.rtl.rt.stop_timeout_s * 1e9);
		}
		if (d->stopping && !d->idle_posted)
			d->idle_posted = rtl_cmds_idle(d->cmds, now) == 0;
		sock_server_service(d->srv, pfd + 1, n - 1);
		rtl_cmds_poll(d->cmds, now, answer, d);
		rtl_super_tick(&d->super, now, d->ctl_r, d->th);
		struct rt_status st;
		if (rt_thread_status(d->th, &st))
			rt_notify_tick(&d->notify, now, st.cycles);
		if (!d->stopping)
			continue;
		struct ch_ctl_rec r;
		if (d->idle_posted && at_rest(d, &r)) {
			fprintf(stderr, "rtloop: at rest (idle, feed 0, top drive stopped): exiting\n");
			return 0;
		}
		if (now > d->stop_deadline_ns) {
			bool have = bus_reader_latest(d->ctl_r, &r) == 1;
			fprintf(stderr,
				"rtloop: not at rest after rtloop.stop_timeout_s (mode %s, feed %g m/s, "
				"top speed command %g rad/s): exiting; the drivers' stale-cmd fallback "
				"takes over\n",
				have ? ctl_mode_name((enum ctl_mode)r.mode) : "?", have ? r.feed_m_s : NAN,
				have ? r.omega_cmd_rad_s : NAN);
			return 1;
		}
	}
}

static void teardown(struct daemon *d)
{
	if (d->th)
		rt_thread_join(d->th); /* the last cycle published the final state */
	if (d->srv)
		sock_server_close(d->srv);
	if (d->rt) {
		ctl_controller_free(d->rt->core.ctl);
		bus_writer_close(d->rt->core.cmd_w);
		bus_writer_close(d->rt->core.ctl_w);
		rtl_chan_close(d->rt->chans.r);
	}
	rtl_chan_close(d->mine);
	bus_reader_close(d->ctl_r);
	rt_proc_release(&d->proc);
	free(d->rt);
	free(d->mbox);
	free(d->cmds);
	free(d->srv);
	if (d->sigfd >= 0)
		close(d->sigfd);
}

int rtl_daemon_run(struct rtl_config *cfg)
{
	static struct daemon d; /* zeroed: teardown() copes with any prefix done */
	d.cfg = cfg;
	d.sigfd = -1;
	d.nschemas = rtl_schemas(cfg, d.schemas);
	rt_notify_init(&d.notify, "rtloop");
	int rc = block_signals(&d) < 0 ? 1 : realtime_checks(&d);
	int ob = rc == 0 ? open_bus(&d) : 0;
	if (ob < 0)
		rc = 1;
	if (rc == 0 && ob == 0) { /* ob 1: stopped before the start, exit 0 */
		int s = start(&d);
		rc = s < 0 ? 1 : s;
	}
	if (rc == 0 && ob == 0)
		rc = main_loop(&d);
	teardown(&d);
	return rc;
}
