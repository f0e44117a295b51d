/*
 * test_gpio_port.c - stepperd's GPIO transport. Virtual chip: the step
 * generator drives the lines for a second while an emulator-side reader
 * rebuilds the position from the STEP edges and the DIR level of each, and
 * finds every step (lost = 0, same position); the limit switches the
 * emulator publishes are what the port reads; set and get make no system
 * call (seccomp strict). Hardware: this machine has no GPIO chip, so
 * opening one must fail with a message naming the chip and the fix.
 */
#include <linux/seccomp.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include "drivers/stepper/dda.h"
#include "drivers/stepper/gpio_port.h"
#include "drivers/stepper/gpio_virtual.h"
#include "tests/testutil.h"

static struct bus_writer *emulator_inputs(const char *inst)
{
	tu_cleanup_channel(inst, CH_GPIO_IN);
	tu_cleanup_channel(inst, CH_GPIO_OUT);
	struct bus_writer *w = bus_writer_open(inst, CH_GPIO_IN, CH_TYPE_GPIO_IN,
					       sizeof(struct ch_gpio_in_rec), NULL);
	assert_non_null(w);
	return w;
}

static void test_virtual_chip_loses_no_edge(void **state)
{
	(void)state;
	const char *inst = tu_instance("gpio");
	struct bus_writer *in = emulator_inputs(inst);
	struct gpio_port port;
	char err[GPIO_ERR_MAX];
	if (gpio_port_open_virtual(&port, inst, (gid_t)-1, 0, err) < 0)
		fail_msg("%s", err);
	struct bus_reader *out = bus_reader_open(inst, CH_GPIO_OUT, CH_TYPE_GPIO_OUT,
						 sizeof(struct ch_gpio_out_rec), BUS_FROM_OLDEST);
	assert_non_null(out);

	const struct dda_params p = { .step_m = 0.625e-6, .v_max_m_s = 0.002, .a_max_m_s2 = 0.05,
				      .tick_ns = 10000, .pulse_ns = 10000, .dir_setup_ns = 20000 };
	struct dda d;
	dda_init(&d, &p, 0);
	int64_t pos = 0, lost_total = 0;
	uint32_t prev = 0;
	struct ch_gpio_out_rec r;
	for (int i = 0; i < 100000; i++) { /* 1 s: forward, then back */
		struct dda_out o;
		dda_tick(&d, i < 60000 ? 0.002 : -0.0015, &o);
		uint32_t lines = GPIO_OUT_ENABLE | (o.step ? GPIO_OUT_STEP : 0) |
				 (o.dir_feed ? GPIO_OUT_DIR : 0);
		assert_int_equal(gpio_port_set(&port, lines, (int64_t)i * 10000), 0);
		if (i % 1000 == 999) { /* the emulator reads every 10 ms */
			uint64_t lost;
			while (bus_reader_next(out, &r, &lost) == 1) {
				lost_total += (int64_t)lost;
				if ((r.levels & GPIO_OUT_STEP) && !(prev & GPIO_OUT_STEP))
					pos += (r.levels & GPIO_OUT_DIR) ? 1 : -1;
				prev = r.levels;
			}
		}
	}
	printf("steps generated %lld, rebuilt from edges %lld, lost %lld\n", (long long)d.pos_steps,
	       (long long)pos, (long long)lost_total);
	assert_int_equal(lost_total, 0);
	assert_int_equal(pos, d.pos_steps);
	assert_true(d.pos_steps > 1000);

	/* a change only: setting the same levels publishes nothing */
	uint64_t head = bus_reader_head(out);
	assert_int_equal(gpio_port_set(&port, prev, 0), 0);
	assert_int_equal(bus_reader_head(out), head);

	/* inputs: what the emulator publishes */
	uint32_t lim;
	assert_int_equal(gpio_port_get(&port, &lim), 0);
	assert_int_equal(lim, 0);
	struct ch_gpio_in_rec ir = { .h.t_ns = 1, .levels = GPIO_IN_LIMIT_UPPER };
	bus_writer_publish(in, &ir, 1);
	assert_int_equal(gpio_port_get(&port, &lim), 0);
	assert_int_equal(lim, GPIO_IN_LIMIT_UPPER);
	bus_reader_close(out);
	gpio_port_close(&port);
	bus_writer_close(in);
}

static void test_virtual_calls_make_no_syscall(void **state)
{
	(void)state;
	const char *inst = tu_instance("gpiort");
	struct bus_writer *in = emulator_inputs(inst);
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		struct gpio_port port;
		char err[GPIO_ERR_MAX];
		if (gpio_port_open_virtual(&port, inst, (gid_t)-1, 0, err) < 0)
			syscall(SYS_exit, 2);
		if (prctl(PR_SET_SECCOMP, SECCOMP_MODE_STRICT) != 0)
			syscall(SYS_exit, 3);
		uint32_t lim;
		for (int i = 0; i < 10000; i++)
			if (gpio_port_set(&port, (uint32_t)i & 3u, i) < 0 || gpio_port_get(&port, &lim) < 0)
				syscall(SYS_exit, 4);
		syscall(SYS_exit, 0);
	}
	int st = tu_wait_child(pid, 10000);
	if (WIFSIGNALED(st))
		fail_msg("killed by signal %d: a virtual GPIO call made a system call", WTERMSIG(st));
	assert_int_equal(WEXITSTATUS(st), 0);
	bus_writer_close(in);
}

static void test_virtual_needs_the_emulator(void **state)
{
	(void)state;
	const char *inst = tu_instance("gpiono");
	tu_cleanup_channel(inst, CH_GPIO_OUT);
	struct gpio_port port;
	char err[GPIO_ERR_MAX];
	assert_int_equal(gpio_port_open_virtual(&port, inst, (gid_t)-1, 0, err), -1);
	assert_non_null(strstr(err, "start rigsim first"));
}

static void test_hardware_chip_missing_is_a_clear_error(void **state)
{
	(void)state;
	struct gpio_hw_cfg cfg = { .step = 17, .dir = 27, .enable = 22, .limit_lower = 5,
				   .limit_upper = 6 };
	snprintf(cfg.chip, sizeof cfg.chip, "gpiochip-rtrig-test-absent");
	struct gpio_port port;
	char err[GPIO_ERR_MAX];
	assert_int_equal(gpio_port_open_hw(&port, &cfg, "rtrig-test", err), -1);
	if (!strstr(err, "GPIO chip \"gpiochip-rtrig-test-absent\": cannot open") ||
	    !strstr(err, "stepperd.chip"))
		fail_msg("unclear error: %s", err);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_virtual_chip_loses_no_edge),
		cmocka_unit_test(test_virtual_calls_make_no_syscall),
		cmocka_unit_test(test_virtual_needs_the_emulator),
		cmocka_unit_test(test_hardware_chip_missing_is_a_clear_error),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
