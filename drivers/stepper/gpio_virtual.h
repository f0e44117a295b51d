/*
 * gpio_virtual.h - the emulator's virtual GPIO chip: two bus channels.
 *   gpio-out (writer: stepperd): one record per change of the output lines,
 *     with the levels after the change and its time, so the emulator sees
 *     every STEP edge with the DIR level it came with, and the bus's exact
 *     lost count proves none was missed;
 *   gpio-in (writer: rigsim): the input lines' levels (limit switches).
 */
#ifndef RTRIG_DRIVERS_STEPPER_GPIO_VIRTUAL_H
#define RTRIG_DRIVERS_STEPPER_GPIO_VIRTUAL_H

#include <stdint.h>

#include "shm/bus.h"
#include "shm/bus_types.h"

#define CH_GPIO_OUT "gpio-out"
#define CH_GPIO_IN "gpio-in"
#define CH_TYPE_GPIO_OUT BUS_TYPE(0x0010, 1)
#define CH_TYPE_GPIO_IN BUS_TYPE(0x0011, 1)
#define GPIO_OUT_CAPACITY 65536u /* 10 s of edges at 3200 steps/s */

struct ch_gpio_out_rec {
	struct bus_rec_head h; /* t_ns: time of the change */
	uint32_t levels;       /* GPIO_OUT_* after the change */
	uint32_t changed;      /* the lines that changed */
};

struct ch_gpio_in_rec {
	struct bus_rec_head h;
	uint32_t levels;       /* GPIO_IN_*, 1 = switch hit */
	uint32_t pad0;
};

_Static_assert(sizeof(struct ch_gpio_out_rec) % 8 == 0, "record size");
_Static_assert(sizeof(struct ch_gpio_in_rec) % 8 == 0, "record size");

#endif
