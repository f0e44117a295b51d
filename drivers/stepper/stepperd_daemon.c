/*
 * stepperd_daemon.c - the stepper driver's lifecycle and main loop (see
 * stepperd_daemon.h for the order of things and the exit statuses).
 *
 * Ownership: the struct stepperd_pulse, the GPIO port and the stepper
 * writer belong to the pulse thread from rt_thread_start() until
 * rt_thread_join() (the join is the hand-back: everything the thread wrote
 * is visible after it); the main thread touches only the pulse's shared
 * atomics meanwhile, and reads the stepper channel through a reader of its
 * own.
 */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include "drivers/stepper/stepperd_attach.h"
#include "drivers/stepper/stepperd_daemon.h"
#include "rtloop/rt_notify.h"

#define HEAP_RESERVE (1u << 20)
#define READY_WAIT_NS (5 * 1000000000LL)
#define LOOP_MS 10

struct daemon {
	const struct stepperd_config *cfg;
	struct rt_proc proc;
	int sigfd;
	struct gpio_port port;
	bool port_open;
	struct bus_writer *out;
	struct bus_reader *self;   /* our own stepper channel, for the stop */
	struct stepperd_pulse *pulse;
	struct rt_thread *th;
	struct stepperd_cmd_link cmd;
	struct rt_notify notify;
	uint64_t port_errors_said;
};

static int block_signals(struct daemon *d)
{
	sigset_t set;
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	if (pthread_sigmask(SIG_BLOCK, &set, NULL) != 0 ||
	    (d->sigfd = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC)) < 0) {
		fprintf(stderr, "stepperd: signalfd: %s\n", strerror(errno));
		return -1;
	}
	return 0;
}

/* Step 2; 0, or the exit status. */
static int realtime_checks(struct daemon *d)
{
	const struct stepperd_params *p = &d->cfg->off.stepperd;
	char why[RT_ERR_MAX];
	if (p->refuse_degraded && rt_probe_fifo(p->priority, why) < 0) {
		fprintf(stderr, "stepperd: refusing to run degraded (stepperd.refuse_degraded): %s\n",
			why);
		return 2;
	}
	rt_proc_setup(&d->proc, HEAP_RESERVE);
	return rt_proc_verdict(&d->proc, "stepperd", "stepperd.refuse_degraded", p->refuse_degraded,
			       true);
}

/* A restart (the channel holds our predecessor's records): the position
 * continues from its last one (stepperd.restore_position). Before the
 * pulse thread starts, so the generator's count is ours alone. */
static void restore_position(struct daemon *d)
{
	const struct stepperd_config *c = d->cfg;
	struct ch_stepper_rec last;
	if (bus_reader_latest(d->self, &last) != 1)
		return; /* a new channel: the count starts at 0 */
	if (!c->off.stepperd.restore_position) {
		fprintf(stderr,
			"stepperd: restarted (epoch %u): counting the position from 0 where the "
			"carriage stands (stepperd.restore_position = false; it was %.6f m)\n",
			bus_reader_epoch(d->self), last.pos_m);
		return;
	}
	dda_init(&d->pulse->dda, &c->pulse.dda, last.pos_steps);
	fprintf(stderr,
		"stepperd: restarted (epoch %u): carriage position %.6f m (%lld microsteps) continued "
		"from the last record of epoch %u, %.3f s old; re-zero if the carriage was moved "
		"meanwhile\n",
		bus_reader_epoch(d->self), last.pos_m, (long long)last.pos_steps, last.h.epoch,
		(double)(bus_now_ns() - last.h.t_ns) * 1e-9);
}

/* Steps 3 and 4; 0, 1 when a signal stopped the wait for rigsim (a stop,
 * not a failure), or -1 (message printed). */
static int open_io(struct daemon *d)
{
	const struct stepperd_config *c = d->cfg;
	char err[STEPPERD_ERR_MAX];
	d->pulse = aligned_alloc(64, (sizeof *d->pulse + 63) & ~(size_t)63);
	if (!d->pulse) {
		fprintf(stderr, "stepperd: out of memory\n");
		return -1;
	}
	memset(d->pulse, 0, sizeof *d->pulse); /* every page faulted in now */
	int po = stepperd_port_open(&d->port, c, d->sigfd, err);
	if (po != 0) {
		fprintf(stderr, "stepperd: %s\n", err);
		return po;
	}
	d->port_open = true;
	stepperd_pulse_init(d->pulse, &c->pulse, &d->port, NULL);
	/* every output deasserted before anything else (ENABLE off) */
	int rc = gpio_port_set(&d->port, d->pulse->outputs, bus_now_ns());
	if (rc < 0) {
		fprintf(stderr, "stepperd: setting the output lines: %s\n", strerror(-rc));
		return -1;
	}
	/* both ends hit at once cannot be the carriage: the wiring or the
	 * inputs' polarity or bias (the pulse thread then holds the feed in
	 * both directions, safe but stuck) */
	uint32_t in = 0;
	rc = gpio_port_get(&d->port, &in);
	if (rc < 0) {
		fprintf(stderr, "stepperd: reading the limit switches: %s\n", strerror(-rc));
		return -1;
	}
	if ((in & (GPIO_IN_LIMIT_LOWER | GPIO_IN_LIMIT_UPPER)) ==
	    (GPIO_IN_LIMIT_LOWER | GPIO_IN_LIMIT_UPPER))
		fprintf(stderr,
			"stepperd: WARNING: both limit switches read hit: the feed is held in "
			"both directions until one reads clear; check their wiring, "
			"stepperd.limits_active_low and stepperd.limits_bias\n");
	struct bus_writer_opts o = { .capacity = (uint32_t)c->off.stepperd.capacity,
				     .gid = c->bus_gid };
	d->out = bus_writer_open(c->off.rtl.bus.instance, CH_STEPPER, CH_TYPE_STEPPER,
				 sizeof(struct ch_stepper_rec), &o);
	d->self = d->out ? bus_reader_open(c->off.rtl.bus.instance, CH_STEPPER, CH_TYPE_STEPPER,
					   sizeof(struct ch_stepper_rec), BUS_FROM_HEAD)
			 : NULL;
	if (!d->self) {
		fprintf(stderr, "stepperd: %s\n", bus_errmsg());
		return -1;
	}
	restore_position(d);
	d->pulse->out = d->out;
	return 0;
}

/* Step 5; 0, -1 (runtime failure) or 2 (refused degraded). */
static int start(struct daemon *d)
{
	const struct stepperd_config *c = d->cfg;
	const struct stepperd_params *p = &c->off.stepperd;
	char err[RT_ERR_MAX];
	struct rt_thread_opts o = {
		.name = "stepperd-pulse",
		.period_ns = c->pulse.dda.tick_ns,
		.priority = p->priority,
		.cpu = p->cpu,
		.refuse_degraded = p->refuse_degraded,
		.stack_bytes = (size_t)p->stack_kib * 1024,
		.cycle = stepperd_pulse_tick,
		.arg = d->pulse,
	};
	d->th = rt_thread_start(&o, err);
	if (!d->th) {
		fprintf(stderr, "stepperd: %s\n", err);
		return p->refuse_degraded ? 2 : -1;
	}
	const char *why;
	if (rt_thread_degraded(d->th, &why))
		fprintf(stderr,
			"stepperd: WARNING: running DEGRADED (SCHED_OTHER: step timing unbounded): "
			"%s. Set stepperd.refuse_degraded = true to refuse instead.\n",
			why);
	struct rt_status st = { 0 };
	for (int64_t t0 = rt_now_ns(); rt_now_ns() - t0 < READY_WAIT_NS;) {
		if (rt_thread_status(d->th, &st) && st.cycles > 0)
			break;
		(void)poll(NULL, 0, 1);
	}
	if (st.cycles == 0) {
		fprintf(stderr, "stepperd: the pulse thread did not complete a tick within 5 s\n");
		return -1;
	}
	char status[448];
	snprintf(status, sizeof status,
		 "running: tick %g s, %s priority %d, GPIO %s, %.4g m per microstep, "
		 "v_max %g m/s, a_max %g m/s^2",
		 p->tick_s, rt_thread_degraded(d->th, NULL) ? "DEGRADED" : "SCHED_FIFO", p->priority,
		 d->port.desc, c->pulse.dda.step_m,
		 p->v_max_m_s, p->a_max_m_s2);
	rt_notify_ready(&d->notify, status);
	fprintf(stderr, "stepperd: %s, bus instance %s\n", status, c->off.rtl.bus.instance);
	return 0;
}

/* Counts the signals read; 0 when none. */
static int read_signals(struct daemon *d)
{
	struct signalfd_siginfo si;
	int n = 0;
	while (read(d->sigfd, &si, sizeof si) == (ssize_t)sizeof si)
		n++;
	return n;
}

static void report_port_errors(struct daemon *d)
{
	uint64_t n = atomic_load_explicit(&d->pulse->port_errors, memory_order_relaxed);
	if (n == d->port_errors_said || (d->port_errors_said && n < d->port_errors_said * 2))
		return; /* the first one, then at each doubling */
	int e = atomic_load_explicit(&d->pulse->last_port_err, memory_order_relaxed);
	fprintf(stderr,
		"stepperd: GPIO line access failed %llu time(s), last: %s (a failed read of "
		"the switches stops the motion)\n",
		(unsigned long long)n, strerror(-e));
	d->port_errors_said = n;
}

/* Steps 6 and 7; the exit status. */
static int main_loop(struct daemon *d)
{
	const struct stepperd_config *c = d->cfg;
	stepperd_cmd_init(&d->cmd, c->off.rtl.bus.instance, c->off.stepperd.attach_timeout_s,
			  rt_now_ns());
	/* the stop: the generator at rest for this long (a last pulse, DIR
	 * hold and setup) */
	const int64_t settle_ns = 2 * (2 * c->pulse.dda.pulse_ns + c->pulse.dda.dir_hold_ns +
				       c->pulse.dda.dir_setup_ns) +
				  2 * c->pulse.publish_ns + 5000000;
	bool stopping = false;
	int64_t deadline = 0, rest_since = 0;
	int64_t rest_pos = 0;
	for (;;) {
		struct pollfd pfd = { .fd = d->sigfd, .events = POLLIN };
		if (poll(&pfd, 1, LOOP_MS) < 0 && errno != EINTR) {
			fprintf(stderr, "stepperd: poll: %s\n", strerror(errno));
			return 1;
		}
		int64_t now = rt_now_ns();
		int sigs = (pfd.revents & POLLIN) ? read_signals(d) : 0;
		if (sigs && stopping) {
			fprintf(stderr, "stepperd: second signal: stopping without waiting for rest\n");
			return 1;
		}
		if (sigs) {
			stopping = true;
			if (sigs > 1) {
				fprintf(stderr, "stepperd: two signals: stopping without waiting\n");
				return 1;
			}
			stepperd_pulse_stop(d->pulse);
			rt_notify_stopping(&d->notify, "stopping: feed ramping to 0");
			fprintf(stderr, "stepperd: stop requested: ramping the feed to 0\n");
			deadline = now + llround((c->off.stepperd.v_max_m_s / c->off.stepperd.a_max_m_s2 +
						  1.0) * 1e9);
		}
		stepperd_cmd_poll(&d->cmd, d->pulse, now);
		report_port_errors(d);
		struct rt_status st;
		if (rt_thread_status(d->th, &st))
			rt_notify_tick(&d->notify, now, st.cycles);
		if (!stopping)
			continue;
		struct ch_stepper_rec r;
		if (bus_reader_latest(d->self, &r) == 1 && r.state == STEPPERD_STOPPING &&
		    r.feed_m_s == 0) {
			if (!rest_since || r.pos_steps != rest_pos) {
				rest_since = now;
				rest_pos = r.pos_steps;
			} else if (now - rest_since >= settle_ns) {
				return 0;
			}
		}
		if (now > deadline) {
			fprintf(stderr,
				"stepperd: the feed did not come to rest within v_max / a_max + 1 s: "
				"disabling the driver anyway\n");
			return 1;
		}
	}
}

static void teardown(struct daemon *d, int rc)
{
	if (d->th)
		rt_thread_join(d->th); /* hands the pulse, port and writer back */
	if (d->port_open && d->out) {
		int prc = stepperd_pulse_disable(d->pulse, rt_now_ns());
		if (prc < 0)
			fprintf(stderr, "stepperd: deasserting ENABLE: %s\n", strerror(-prc));
		else if (d->th)
			fprintf(stderr,
				"stepperd: %s: position %.9g m (%lld microsteps), step overruns %llu, "
				"ENABLE deasserted\n",
				rc == 0 ? "at rest" : "stopped", (double)d->pulse->dda.pos_steps *
				d->cfg->pulse.dda.step_m, (long long)d->pulse->dda.pos_steps,
				(unsigned long long)(d->pulse->dda.late_steps + d->pulse->overruns));
	} /* else ENABLE was never asserted: open_io() deasserted it first */
	if (d->port_open)
		gpio_port_close(&d->port);
	stepperd_cmd_close(&d->cmd);
	bus_reader_close(d->self);
	bus_writer_close(d->out);
	rt_proc_release(&d->proc);
	free(d->pulse);
	if (d->sigfd >= 0)
		close(d->sigfd);
}

int stepperd_daemon_run(const struct stepperd_config *cfg)
{
	static struct daemon d; /* zeroed: teardown() copes with any prefix done */
	d.cfg = cfg;
	d.sigfd = -1;
	rt_notify_init(&d.notify, "stepperd");
	int rc = block_signals(&d) < 0 ? 1 : realtime_checks(&d);
	int io = rc == 0 ? open_io(&d) : 0;
	if (io < 0)
		rc = 1;
	if (rc == 0 && io == 0) { /* io 1: stopped before the start, exit 0 */
		int s = start(&d);
		rc = s < 0 ? 1 : s;
	}
	if (rc == 0 && io == 0)
		rc = main_loop(&d);
	teardown(&d, rc);
	return rc;
}
