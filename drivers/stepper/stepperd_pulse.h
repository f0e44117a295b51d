/*
 * stepperd_pulse.h - stepperd's per-tick logic: what the SCHED_FIFO pulse
 * thread does every tick_s, pure apart from its three handles (the GPIO
 * port, the cmd reader, the stepper writer), so the tests drive it with a
 * fake port and a fake clock.
 *
 * One tick (stepperd_pulse_tick):
 *   1. inputs: the limit switches (gpio_port_get; a failed read counts as
 *      both switches hit: no motion on lines we cannot read);
 *   2. command: the newest cmd record's feed_m_s, or 0 on stepperd's own
 *      authority when there is no reader yet, no record yet, its heartbeat
 *      is older than cmd_stale_ns, the main thread found its writer dead,
 *      or a stop was asked; the DDA then ramps to 0 at a_max;
 *   3. limit rule: a hit switch halts a motion toward it at once
 *      (dda_halt), a command toward it is clamped to 0, away is allowed
 *      (lower = feed end, + direction; upper = retract end);
 *   4. dda_tick, then a ch_stepper_rec when publish_ns has passed on the
 *      planned-time grid (pos_m = pos_steps * step_m);
 *   5. the outputs: STEP, DIR (dir_feed_high polarity) and ENABLE
 *      (enable_active_low polarity), ENABLE asserted only once the first
 *      record is out.
 *
 * Invariants
 *  - The tick makes no allocation, no stdio, and no system call besides
 *    those of the port (virtual: none; hardware: one ioctl per set/get).
 *  - Threads: the tick runs on one thread (the pulse thread); everything
 *    in struct stepperd_pulse except the fields marked "shared" belongs to
 *    it while it runs. The shared fields are C11 atomics, each access's
 *    ordering commented with its pair.
 *  - The cmd reader is handed over once, main -> pulse thread, through
 *    cmd_handoff (release in stepperd_pulse_offer_cmd / acquire in the
 *    tick); the pulse thread never closes it.
 */
#ifndef RTRIG_DRIVERS_STEPPER_STEPPERD_PULSE_H
#define RTRIG_DRIVERS_STEPPER_STEPPERD_PULSE_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "drivers/stepper/dda.h"
#include "drivers/stepper/gpio_port.h"
#include "rtloop/rt_thread.h"
#include "shm/bus.h"
#include "shm/channels.h"

/* ch_stepper_rec.state */
enum stepperd_state {
	STEPPERD_STARTING = 0,  /* no fresh cmd record seen yet: feed 0 */
	STEPPERD_RUNNING = 1,   /* following cmd */
	STEPPERD_CMD_STALE = 2, /* cmd stale or its writer dead: ramping to 0 */
	STEPPERD_LIMIT = 3,     /* following cmd, a limit switch is hit */
	STEPPERD_STOPPING = 4,  /* SIGTERM/SIGINT: ramping to 0 before exit */
	STEPPERD_STOPPED = 5,   /* the last record: ENABLE deasserted, exiting */
};

const char *stepperd_state_name(uint32_t state);

struct stepperd_pulse_cfg {
	struct dda_params dda;
	bool enable_active_low;   /* the driver is enabled by a low ENABLE line */
	bool dir_feed_high;       /* DIR high moves the carriage toward the rock */
	int64_t cmd_stale_ns;     /* cmd heartbeat older than this: stale */
	int64_t publish_ns;       /* stepper record period, a whole number of ticks */
	int64_t limit_release_ns; /* a hit switch counts until it reads clear this long */
};

struct stepperd_pulse {
	struct stepperd_pulse_cfg c;
	struct dda dda;
	struct gpio_port *port;
	struct bus_writer *out;   /* the stepper channel */
	struct bus_reader *cmd;   /* taken from cmd_handoff; NULL until then */
	/* pulse thread's own state */
	int64_t next_pub_ns;      /* planned time of the next record; 0: first tick */
	bool published;           /* the first record is out (ENABLE may assert) */
	bool had_fresh;           /* a fresh cmd has been seen (STARTING is over) */
	double cmd_m_s;           /* the command in effect this tick */
	uint32_t limits;          /* CH_LIMIT_* this tick (hit, or released too recently) */
	int64_t clear_since_ns[2]; /* lower, upper: reading clear since (0: reads hit) */
	uint32_t state;           /* enum stepperd_state this tick */
	uint64_t overruns;        /* the pulse thread's skipped periods */
	uint32_t outputs;         /* GPIO_OUT_* levels set this tick */
	/* shared with the main thread */
	_Atomic(struct bus_reader *) cmd_handoff;
	_Atomic bool cmd_dead;    /* main: the cmd writer's lock is gone */
	_Atomic bool stopping;    /* main: stop asked, command 0 */
	_Atomic uint64_t port_errors; /* set/get failures (pulse thread writes) */
	_Atomic int last_port_err;    /* the last one's negative errno */
};

/*
 * Prepares s for its first tick: the DDA at position 0, every output
 * deasserted. port and out stay owned by the caller.
 */
void stepperd_pulse_init(struct stepperd_pulse *s, const struct stepperd_pulse_cfg *c,
			 struct gpio_port *port, struct bus_writer *out);

/* The output levels for the DDA's lines and an ENABLE state, with the
 * configured polarities. */
uint32_t stepperd_pulse_lines(const struct stepperd_pulse_cfg *c, bool step, bool dir_feed,
			      bool enabled);

/* Main thread, once: hands the cmd reader to the pulse thread. */
void stepperd_pulse_offer_cmd(struct stepperd_pulse *s, struct bus_reader *r);

/* Main thread: the cmd writer's death as found by bus_reader_writer_alive. */
void stepperd_pulse_set_cmd_dead(struct stepperd_pulse *s, bool dead);

/* Main thread: from now on the command is 0 (state STOPPING). */
void stepperd_pulse_stop(struct stepperd_pulse *s);

/* The tick (rt_cycle_fn shape: arg is the struct stepperd_pulse). */
void stepperd_pulse_tick(void *arg, const struct rt_tick *t);

/*
 * After the pulse thread has been joined (or before it starts): STEP low,
 * ENABLE deasserted, DIR kept, and a last record with state STOPPED.
 * Returns the port's status (0 or a negative errno).
 */
int stepperd_pulse_disable(struct stepperd_pulse *s, int64_t now_ns);

/* Fills r with the current state (used by the tick and the last record). */
void stepperd_pulse_record(const struct stepperd_pulse *s, int64_t now_ns,
			   struct ch_stepper_rec *r);

#endif
