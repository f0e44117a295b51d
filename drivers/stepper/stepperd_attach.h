/*
 * stepperd_attach.h - stepperd's non-real-time links to the other
 * processes, run by the main thread:
 *   - the GPIO port: libgpiod lines, or the emulator's virtual chip after
 *     waiting (bounded, interruptible by a signal) for rigsim's gpio-in
 *     channel, with one message naming rigsim;
 *   - the cmd channel: opened as soon as rtloop has created it (retried at
 *     every call), one reader handed to the pulse thread and one kept here
 *     for the writer's liveness (readers are single-thread handles); a dead
 *     writer (its lock gone) or a replaced segment is passed to the pulse
 *     thread as "dead", which stops the feed like a stale cmd.
 *
 * Invariant: messages are printed on transitions only (attached, dead,
 * back), never once per call.
 */
#ifndef RTRIG_DRIVERS_STEPPER_STEPPERD_ATTACH_H
#define RTRIG_DRIVERS_STEPPER_STEPPERD_ATTACH_H

#include <stdbool.h>
#include <stdint.h>

#include "drivers/stepper/stepperd_config.h"
#include "drivers/stepper/stepperd_pulse.h"

#define STEPPERD_ERR_MAX 512

/*
 * Opens the port of c->off.stepperd.gpio. stop_fd (a signalfd, or -1) is
 * watched while waiting for rigsim. 0; 1 when a signal stopped the wait (a
 * stop asked for, not a failure; err says so); -1 with err (no
 * "stepperd: ").
 */
int stepperd_port_open(struct gpio_port *p, const struct stepperd_config *c, int stop_fd,
		       char err[STEPPERD_ERR_MAX]);

struct stepperd_cmd_link {
	const char *instance;
	struct bus_reader *rt;     /* handed to the pulse thread */
	struct bus_reader *mine;   /* liveness checks here */
	int64_t started_ns, next_check_ns, check_ns;
	double attach_timeout_s;
	bool said_wait, said_timeout, said_error, dead;
};

void stepperd_cmd_init(struct stepperd_cmd_link *l, const char *instance,
		       double attach_timeout_s, int64_t now_ns);

/* One turn of the main loop: attach, or judge the writer's liveness. */
void stepperd_cmd_poll(struct stepperd_cmd_link *l, struct stepperd_pulse *s, int64_t now_ns);

/* After the pulse thread was joined. */
void stepperd_cmd_close(struct stepperd_cmd_link *l);

#endif
