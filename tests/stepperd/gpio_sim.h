/*
 * gpio_sim.h - a GPIO chip of the test's own from the kernel's gpio-sim
 * (configfs /sys/kernel/config/gpio-sim; Documentation/admin-guide/gpio/
 * gpio-sim.rst): one bank of lines, its outputs read back and its inputs
 * driven through the chip's sysfs attributes (sim_gpioN/value, .../pull).
 * So the libgpiod path runs against a real character device without ever
 * touching a chip that drives hardware.
 *
 * Invariant: gpio_sim_destroy() removes only what gpio_sim_create() made.
 */
#ifndef RTRIG_TESTS_STEPPERD_GPIO_SIM_H
#define RTRIG_TESTS_STEPPERD_GPIO_SIM_H

#include <stdbool.h>
#include <stddef.h>

struct gpio_sim {
	char dir[160];       /* the configfs device directory */
	char dev_name[64];   /* the platform device, "gpio-sim.N" */
	char chip_name[48];  /* "gpiochipN" */
	char chip_path[64];  /* "/dev/gpiochipN" */
	bool live;
};

/* Creates and enables a chip of nlines lines. 0, or -errno with why in err
 * (-ENOENT: no gpio-sim here). */
int gpio_sim_create(struct gpio_sim *s, unsigned nlines, char *err, size_t errlen);
/* The level of a line (an output as the consumer drives it, an input as
 * pulled): 0 or 1, or -errno. */
int gpio_sim_value(const struct gpio_sim *s, unsigned line);
/* Pulls a line up (true) or down. 0, or -errno. */
int gpio_sim_pull(const struct gpio_sim *s, unsigned line, bool up);
void gpio_sim_destroy(struct gpio_sim *s);

#endif
