/*
 * emu_gpio.h - the emulator's side of the virtual GPIO chip
 * (drivers/stepper/gpio_virtual.h): it reads every record of the gpio-out
 * channel that stepperd writes, counts each STEP rising edge with the DIR
 * level it came with (the lead screw's microsteps), and drives the limit
 * switches on gpio-in from the carriage position, with the test hook's
 * switch faults.
 *
 * Invariants
 *  - Every gpio-out record is read once, in order; the bus's exact lost
 *    count is accumulated (gpio_lost) and must stay 0.
 *  - A STEP edge moves the carriage only while ENABLE says the driver is
 *    enabled (polarity stepperd.enable_active_low); others are counted.
 *  - The gpio-out reader is attached by the non-real-time thread when
 *    stepperd creates the channel and handed over through an atomic
 *    pointer; emu_gpio_tick() makes no system call and no allocation.
 *  - gpio-in is published on every change of the switch levels; its
 *    heartbeat is refreshed every tick.
 */
#ifndef RTRIG_RIGSIM_EMU_GPIO_H
#define RTRIG_RIGSIM_EMU_GPIO_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "shm/bus.h"
#include "tools/rigsim/emu_schema.h"
#include "tools/rigsim/prng.h"

struct emu_gpio {
	struct bus_writer *in_w;           /* gpio-in, ours */
	_Atomic(struct bus_reader *) out_r; /* gpio-out, stepperd's; NULL until attached */
	bool enable_active_low, dir_feed_high;
	double limit_lower_m, limit_upper_m;
	int fault, fault_switch;
	int64_t bounce_ns;
	struct prng g;
	/* state */
	int64_t steps;                     /* net microsteps, + toward the rock */
	uint64_t edges, disabled_edges, lost;
	uint32_t out_levels;               /* GPIO_OUT_* last seen */
	uint32_t in_levels;                /* GPIO_IN_* as last published */
	bool truth[2];                     /* each switch's true state */
	int64_t bounce_until_ns[2];
	bool published;
	int64_t started_ns;                /* when gpio-in was created */
	uint32_t first_epoch;              /* the writer's epoch at attach */
};

/* Creates gpio-in. 0, or -1 with err. */
int emu_gpio_open(struct emu_gpio *e, const char *instance, gid_t gid, const struct emu_params *p,
		  bool enable_active_low, bool dir_feed_high, char err[256]);

/* Non-real-time thread: tries to attach gpio-out once stepperd created it.
 * true once attached; a wrong layout is reported in err and returns false
 * (err[0] set). */
bool emu_gpio_attach(struct emu_gpio *e, const char *instance, char err[256]);

/* Real-time thread, once per model step: emu_gpio_edges() reads the edges
 * since the last call (into steps and the counters), then
 * emu_gpio_switches() drives the switches for the new carriage position. */
void emu_gpio_edges(struct emu_gpio *e);
void emu_gpio_switches(struct emu_gpio *e, double carriage_m, int64_t now_ns);

/* The switches as they read, CH_LIMIT_* bits (GPIO_IN_* have the same values). */
uint32_t emu_gpio_limits(const struct emu_gpio *e);

void emu_gpio_close(struct emu_gpio *e);

#endif
