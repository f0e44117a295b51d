/*
 * stepperd_schema.h - the [stepperd] section of the rig's INI files: the
 * GPIO transport and lines, the step generator's timing and limits, the
 * pulse thread, the stepper channel and the stale-command rule. The travel
 * per microstep is the rig's mechanics ([axial] pitch_m, steps_per_rev,
 * microsteps), read from the plant's section so one file cannot hold two
 * lead screws.
 *
 * Invariant: the table in stepperd_schema.c holds the only copy of each
 * key's default, unit and range; config/sim.ini documents them.
 */
#ifndef RTRIG_DRIVERS_STEPPER_STEPPERD_SCHEMA_H
#define RTRIG_DRIVERS_STEPPER_STEPPERD_SCHEMA_H

#include <stdbool.h>

#include "rtloop/cfg.h"

enum stepperd_gpio { STEPPERD_GPIO_HW = 0, STEPPERD_GPIO_VIRTUAL = 1 };
/* Order of the limits_bias names in stepperd_schema.c. */
enum stepperd_bias {
	STEPPERD_BIAS_AUTO = 0, /* from the polarity: pull-up when active low, else pull-down */
	STEPPERD_BIAS_PULL_UP = 1,
	STEPPERD_BIAS_PULL_DOWN = 2,
	STEPPERD_BIAS_DISABLE = 3,
	STEPPERD_BIAS_AS_IS = 4,
};

struct stepperd_params {
	int gpio;                 /* enum stepperd_gpio */
	char chip[64];            /* hw: gpiochip name or /dev path */
	int step_line, dir_line, enable_line, limit_lower_line, limit_upper_line;
	bool limits_active_low;   /* hw: a hit switch pulls its line low */
	int limits_bias;          /* hw: enum stepperd_bias of the limit inputs */
	bool enable_active_low;   /* the driver is enabled by a low ENABLE line */
	bool dir_feed_high;       /* DIR high moves the carriage toward the rock */
	double tick_s;            /* pulse thread period */
	double pulse_s;           /* minimum STEP high and low time */
	double dir_setup_s;       /* minimum DIR-to-STEP setup time */
	double dir_hold_s;        /* minimum STEP-rising-to-DIR hold time */
	double v_max_m_s;         /* feed speed limit */
	double a_max_m_s2;        /* feed acceleration limit */
	double cmd_stale_s;       /* cmd older than this: the feed is stopped */
	double limit_release_s;   /* a hit switch counts until it reads clear this long */
	double publish_s;         /* stepper channel record period */
	bool restore_position;    /* a restart continues from the channel's last position */
	int capacity;             /* slots of the stepper ring, power of two */
	int priority;             /* SCHED_FIFO priority of the pulse thread */
	int cpu;                  /* CPU to pin it to, -1 for none */
	bool refuse_degraded;     /* exit 2 rather than run without real-time */
	int stack_kib;            /* pulse thread stack, prefaulted */
	double attach_timeout_s;  /* wait this long for the chip; warn after this long without cmd */
};

struct cfg_schema stepperd_schema(struct stepperd_params *p);

/* Cross-key checks. NULL, or why not. */
const char *stepperd_params_check(const struct stepperd_params *p);

#endif
