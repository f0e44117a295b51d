/*
 * stepperd_schema.c - the [stepperd] schema table and its checks (see
 * stepperd_schema.h).
 *
 * Defaults: a 10 kHz pulse thread with 5 us pulses gives STEP one tick high
 * and one low at most, so at most 5000 steps/s; the feed limit 2 mm/s (as
 * control.feed_max_m_s) is 3200 microsteps/s with the default screw
 * (0.625 um per microstep). The acceleration limit is twice the
 * controller's (control.feed_accel_max_m_s2), so the generator follows the
 * controller's ramps without lagging them.
 */
#include <math.h>

#include "drivers/stepper/stepperd_schema.h"
#include "rtloop/cfg_rows.h"

#define ROW_SECTION "stepperd"
#define ROW_STRUCT struct stepperd_params

static const char *const gpios[] = { "hw", "virtual", NULL };
static const char *const biases[] = { "auto", "pull-up", "pull-down", "disable", "as-is", NULL };

static const struct cfg_key keys[] = {
	ROW_E(gpio, "hw", gpios,
	      "GPIO transport: hw (libgpiod character device) or virtual (rigsim's chip on the bus)"),
	ROW_S(chip, "gpiochip0", 1,
	      "hw: GPIO chip: a name (gpiochip0), a /dev path, a label (pinctrl-bcm2711 on a "
	      "Raspberry Pi 4, pinctrl-rp1 on a Pi 5: the same on every kernel) or a number; "
	      "stepperd's start-up line names the chip it opened and its label"),
	ROW_I(step_line, "17", "", 0, 1023, "hw: line offset of STEP"),
	ROW_I(dir_line, "27", "", 0, 1023, "hw: line offset of DIR"),
	ROW_I(enable_line, "22", "", 0, 1023, "hw: line offset of ENABLE"),
	ROW_I(limit_lower_line, "23", "", 0, 1023, "hw: line offset of the feed-end limit switch"),
	ROW_I(limit_upper_line, "24", "", 0, 1023,
	      "hw: line offset of the retract-end limit switch"),
	ROW_B(limits_active_low, "true", "hw: a hit limit switch pulls its line low"),
	ROW_E(limits_bias, "auto", biases,
	      "hw: the limit inputs' bias: auto (pull-up when limits_active_low, else "
	      "pull-down: an open switch reads clear), pull-up, pull-down, disable (external "
	      "resistors) or as-is (the chip's own state, e.g. a Raspberry Pi's pull-down on "
	      "lines 9-27, which reads an open active-low switch as hit); needs Linux 5.5 "
	      "unless as-is"),
	ROW_B(enable_active_low, "true", "the stepper driver is enabled by a low ENABLE line"),
	ROW_B(dir_feed_high, "true", "DIR high moves the carriage toward the rock"),
	ROW_D(tick_s, "0.0001", "s", 2e-5, 0.01, "pulse thread period (the step generator's tick)"),
	ROW_D(pulse_s, "5e-6", "s", 1e-7, 0.01, "minimum STEP high time (and low time)"),
	ROW_D(dir_setup_s, "5e-6", "s", 0, 0.01, "minimum time from a DIR change to a STEP edge"),
	ROW_D(dir_hold_s, "5e-6", "s", 0, 0.01,
	      "minimum time from a STEP rising edge to a DIR change (the driver's DIR hold)"),
	ROW_D(v_max_m_s, "0.002", "m/s", 1e-7, 0.1, "feed speed limit"),
	ROW_D(a_max_m_s2, "0.1", "m/s^2", 1e-6, 100, "feed acceleration limit"),
	ROW_D(cmd_stale_s, "0.05", "s", 0.001, 10,
	      "the cmd channel older than this (or its writer dead): the feed is stopped"),
	ROW_D(limit_release_s, "0.02", "s", 0, 1,
	      "a hit limit switch counts as hit until it has read clear this long without a "
	      "break (debounce; hits count at once)"),
	ROW_D(publish_s, "0.001", "s", 1e-4, 1, "stepper channel record period"),
	ROW_B(restore_position, "true",
	      "a restarted stepperd continues the carriage position from its channel's last "
	      "record (else it counts from 0 where the carriage stands)"),
	ROW_I(capacity, "4096", "records", 2, 1 << 20,
	      "slots of the stepper ring (power of two; 4 s of records at 1 kHz)"),
	ROW_I(priority, "70", "", 1, 99, "SCHED_FIFO priority of the pulse thread"),
	ROW_I(cpu, "-1", "", -1, 1023, "CPU the pulse thread is pinned to (-1: none)"),
	ROW_B(refuse_degraded, "false",
	      "exit (status 2) instead of running without SCHED_FIFO or locked memory"),
	ROW_I(stack_kib, "256", "KiB", 128, 65536, "pulse thread stack, prefaulted"),
	ROW_D(attach_timeout_s, "10", "s", 0, 3600,
	      "virtual: wait this long for rigsim's chip, then exit 1; the cmd channel (rtloop) "
	      "is awaited without end, feed 0, with a warning after this long"),
};

struct cfg_schema stepperd_schema(struct stepperd_params *p)
{
	return ROW_SCHEMA(keys, p);
}

const char *stepperd_params_check(const struct stepperd_params *p)
{
	if (p->gpio == STEPPERD_GPIO_HW && p->limits_active_low &&
	    p->limits_bias == STEPPERD_BIAS_PULL_DOWN)
		return "stepperd.limits_bias: pull-down with stepperd.limits_active_low = true: "
		       "an open switch would read hit; use pull-up (or disable with external "
		       "pull-ups)";
	if (p->gpio == STEPPERD_GPIO_HW && !p->limits_active_low &&
	    p->limits_bias == STEPPERD_BIAS_PULL_UP)
		return "stepperd.limits_bias: pull-up with stepperd.limits_active_low = false: "
		       "an open switch would read hit; use pull-down (or disable with external "
		       "pull-downs)";
	if (p->publish_s < p->tick_s)
		return "stepperd.publish_s must not be shorter than stepperd.tick_s";
	if (p->pulse_s > p->tick_s * 100)
		return "stepperd.pulse_s must not exceed 100 ticks (stepperd.tick_s)";
	if ((p->capacity & (p->capacity - 1)) != 0)
		return "stepperd.capacity: must be a power of two";
	if (p->cmd_stale_s < 2 * p->tick_s)
		return "stepperd.cmd_stale_s must be at least two ticks (stepperd.tick_s)";
	if (fabs(remainder(p->publish_s, p->tick_s)) > 1e-9)
		return "stepperd.publish_s must be a whole number of ticks (stepperd.tick_s)";
	return NULL;
}
