/*
 * stepperd_attach.c - the GPIO port's opening and the cmd channel's
 * attachment and liveness (see stepperd_attach.h).
 */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>

#include "drivers/stepper/gpio_virtual.h"
#include "drivers/stepper/stepperd_attach.h"

#define WAIT_STEP_MS 10
#define DEAD_CHECK_NS (20 * 1000000LL)

/* Waits for gpio-in to have a writer. 0; 1 when a signal stopped the wait
 * (err says so); -1 with err. */
static int wait_gpio_in(const char *inst, double timeout_s, int stop_fd, char err[STEPPERD_ERR_MAX])
{
	int64_t t0 = bus_now_ns();
	bool said = false;
	for (;;) {
		struct bus_reader *r = bus_reader_open(inst, CH_GPIO_IN, CH_TYPE_GPIO_IN,
						       sizeof(struct ch_gpio_in_rec), BUS_FROM_HEAD);
		if (r) {
			bus_reader_close(r);
			return 0;
		}
		int e = errno;
		if (e != ENOENT && e != EAGAIN) {
			snprintf(err, STEPPERD_ERR_MAX, "virtual GPIO chip: %s", bus_errmsg());
			return -1;
		}
		double waited = (double)(bus_now_ns() - t0) * 1e-9;
		struct pollfd pfd = { .fd = stop_fd, .events = POLLIN };
		bool stopped = stop_fd >= 0 && poll(&pfd, 1, 0) > 0;
		if (stopped) {
			snprintf(err, STEPPERD_ERR_MAX,
				 "stopped after %.1f s of waiting for rigsim's virtual GPIO chip "
				 "(channel %s on bus instance \"%s\"); nothing was started",
				 waited, CH_GPIO_IN, inst);
			return 1;
		}
		if (waited >= timeout_s) {
			snprintf(err, STEPPERD_ERR_MAX,
				 "gave up after %.1f s: the virtual GPIO chip's inputs (channel %s on "
				 "bus instance \"%s\") have no writer: start rigsim first (it plays "
				 "the limit switches and counts the steps), check bus.instance, or "
				 "raise stepperd.attach_timeout_s",
				 waited, CH_GPIO_IN, inst);
			return -1;
		}
		if (!said) {
			fprintf(stderr,
				"stepperd: waiting up to %.1f s for rigsim's virtual GPIO chip (channel "
				"%s on bus instance \"%s\")\n",
				timeout_s, CH_GPIO_IN, inst);
			said = true;
		}
		(void)poll(NULL, 0, WAIT_STEP_MS);
	}
}

/* The limit inputs' bias: the configured one, or auto's (an open switch
 * reads clear: pulled up when a hit pulls the line low, else down). */
static int bias_of(const struct stepperd_params *s)
{
	switch (s->limits_bias) {
	case STEPPERD_BIAS_PULL_UP: return GPIO_BIAS_PULL_UP;
	case STEPPERD_BIAS_PULL_DOWN: return GPIO_BIAS_PULL_DOWN;
	case STEPPERD_BIAS_DISABLE: return GPIO_BIAS_DISABLE;
	case STEPPERD_BIAS_AS_IS: return GPIO_BIAS_AS_IS;
	default: return s->limits_active_low ? GPIO_BIAS_PULL_UP : GPIO_BIAS_PULL_DOWN;
	}
}

int stepperd_port_open(struct gpio_port *p, const struct stepperd_config *c, int stop_fd,
		       char err[STEPPERD_ERR_MAX])
{
	const struct stepperd_params *s = &c->off.stepperd;
	char gerr[GPIO_ERR_MAX];
	/* at open: STEP low, DIR low, the driver disabled */
	uint32_t initial = s->enable_active_low ? GPIO_OUT_ENABLE : 0;
	if (s->gpio == STEPPERD_GPIO_VIRTUAL) {
		int w = wait_gpio_in(c->off.rtl.bus.instance, s->attach_timeout_s, stop_fd, err);
		if (w != 0)
			return w;
		if (gpio_port_open_virtual(p, c->off.rtl.bus.instance, c->bus_gid, initial, gerr) < 0) {
			snprintf(err, STEPPERD_ERR_MAX, "%s", gerr);
			return -1;
		}
		return 0;
	}
	struct gpio_hw_cfg hw = {
		.step = (unsigned)s->step_line,
		.dir = (unsigned)s->dir_line,
		.enable = (unsigned)s->enable_line,
		.limit_lower = (unsigned)s->limit_lower_line,
		.limit_upper = (unsigned)s->limit_upper_line,
		.limits_active_low = s->limits_active_low,
		.limits_bias = bias_of(s),
		.initial_out = initial,
	};
	snprintf(hw.chip, sizeof hw.chip, "%s", s->chip);
	if (gpio_port_open_hw(p, &hw, "stepperd", gerr) < 0) {
		snprintf(err, STEPPERD_ERR_MAX, "%s", gerr);
		return -1;
	}
	return 0;
}

void stepperd_cmd_init(struct stepperd_cmd_link *l, const char *instance,
		       double attach_timeout_s, int64_t now_ns)
{
	*l = (struct stepperd_cmd_link){ .instance = instance, .started_ns = now_ns,
					 .check_ns = DEAD_CHECK_NS,
					 .attach_timeout_s = attach_timeout_s };
}

static struct bus_reader *open_cmd(const struct stepperd_cmd_link *l)
{
	return bus_reader_open(l->instance, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec),
			       BUS_FROM_HEAD);
}

static void attach(struct stepperd_cmd_link *l, struct stepperd_pulse *s, int64_t now_ns)
{
	struct bus_reader *a = open_cmd(l), *b = a ? open_cmd(l) : NULL;
	if (a && b) {
		l->mine = b;
		l->rt = a;
		stepperd_pulse_offer_cmd(s, a);
		fprintf(stderr, "stepperd: cmd channel attached (writer pid %d): following it\n",
			(int)bus_reader_writer_pid(b));
		l->next_check_ns = now_ns;
		return;
	}
	int e = errno;
	if (e != ENOENT && e != EAGAIN && !l->said_error) {
		fprintf(stderr, "stepperd: cmd channel: %s (still retrying; the feed stays at 0)\n",
			bus_errmsg());
		l->said_error = true;
	}
	bus_reader_close(a);
	double waited = (double)(now_ns - l->started_ns) * 1e-9;
	if (!l->said_wait) {
		fprintf(stderr,
			"stepperd: waiting for the cmd channel (rtloop) on bus instance \"%s\"; "
			"the feed is 0 until then\n",
			l->instance);
		l->said_wait = true;
	}
	if (waited >= l->attach_timeout_s && !l->said_timeout) {
		fprintf(stderr,
			"stepperd: WARNING: no cmd channel after stepperd.attach_timeout_s = %g s: "
			"is rtloop running on bus instance \"%s\"? Still waiting, feed at 0\n",
			l->attach_timeout_s, l->instance);
		l->said_timeout = true;
	}
}

void stepperd_cmd_poll(struct stepperd_cmd_link *l, struct stepperd_pulse *s, int64_t now_ns)
{
	if (!l->rt) {
		attach(l, s, now_ns);
		return;
	}
	if (now_ns < l->next_check_ns)
		return;
	l->next_check_ns = now_ns + l->check_ns;
	int alive = bus_reader_writer_alive(l->mine);
	bool replaced = bus_reader_replaced(l->mine);
	bool dead = alive == 0 || replaced;
	if (dead != l->dead) {
		if (dead)
			fprintf(stderr,
				"stepperd: cmd writer %s: the feed ramps to 0 on stepperd's own "
				"authority\n",
				replaced ? "replaced its segment (restart stepperd to follow the new "
					   "one)"
					 : "is dead (no lock)");
		else
			fprintf(stderr, "stepperd: cmd writer alive again (pid %d): following it\n",
				(int)bus_reader_writer_pid(l->mine));
		l->dead = dead;
		stepperd_pulse_set_cmd_dead(s, dead);
	}
	if (alive < 0 && !l->said_error) {
		fprintf(stderr, "stepperd: cmd liveness: %s\n", bus_errmsg());
		l->said_error = true;
	}
}

void stepperd_cmd_close(struct stepperd_cmd_link *l)
{
	bus_reader_close(l->rt);
	bus_reader_close(l->mine);
	l->rt = l->mine = NULL;
}
