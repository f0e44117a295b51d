/*
 * dda.h - the lead screw's step generator (a DDA), pure: called once per
 * tick of stepperd's SCHED_FIFO pulse thread with the commanded feed
 * velocity, it returns the levels of the STEP and DIR lines for that tick.
 *
 * Per tick: the velocity follows the command within the acceleration limit
 * (through zero when the direction reverses) and the speed limit; the step
 * phase accumulates |v| * tick / step_m; a whole step becomes a STEP pulse.
 *
 * Invariants (the driver's timing contract, proven by the tests):
 *  - STEP is high for exactly ceil(pulse_ns / tick) ticks and then low for
 *    at least as long before the next pulse: the step rate never exceeds
 *    1 / (2 * pulse ticks) whatever the command;
 *  - DIR changes only when STEP has been low since the previous tick (never
 *    at a STEP edge) and dir_hold_ns have passed since the last STEP rising
 *    edge (the edge the driver latches DIR on), and no STEP rising edge
 *    comes within dir_setup_ns of a DIR change;
 *  - pos_steps counts every rising edge, + in the feed direction: it is
 *    where the carriage is, in microsteps, if no step was lost;
 *  - no allocation, no system call, bounded time: RT-safe.
 */
#ifndef RTRIG_DRIVERS_STEPPER_DDA_H
#define RTRIG_DRIVERS_STEPPER_DDA_H

#include <stdbool.h>
#include <stdint.h>

struct dda_params {
	double step_m;        /* carriage travel per microstep */
	double v_max_m_s;     /* speed limit */
	double a_max_m_s2;    /* acceleration limit */
	int64_t tick_ns;      /* pulse thread period */
	int64_t pulse_ns;     /* minimum STEP high (and low) time */
	int64_t dir_setup_ns; /* minimum DIR-to-STEP setup time */
	int64_t dir_hold_ns;  /* minimum STEP-rising-to-DIR hold time */
};

struct dda {
	struct dda_params p;
	uint32_t pulse_ticks, setup_ticks, hold_ticks;
	double v_m_s;         /* current velocity, + toward the rock */
	double phase;         /* fraction of a step accumulated, 0..1 */
	bool dir_feed;        /* DIR level: true = feed direction */
	bool step_level;
	uint32_t high_left;   /* ticks STEP stays high */
	uint32_t low_left;    /* ticks STEP must stay low */
	uint32_t setup_left;  /* ticks before a STEP may rise after a DIR change */
	uint32_t hold_left;   /* ticks before DIR may change after a STEP rise */
	int64_t pos_steps;
	uint64_t late_steps;  /* steps due while a pulse or setup was running */
};

/* NULL when usable, else why not (static text). */
const char *dda_params_check(const struct dda_params *p);

void dda_init(struct dda *d, const struct dda_params *p, int64_t pos_steps);

struct dda_out {
	bool step;            /* STEP line level for this tick */
	bool dir_feed;        /* DIR line level for this tick */
};

/* One tick with commanded velocity v_cmd_m_s (+ toward the rock). */
void dda_tick(struct dda *d, double v_cmd_m_s, struct dda_out *o);

/* Stops at once (limit switch, e-stop): velocity and phase to zero. */
void dda_halt(struct dda *d);

#endif
