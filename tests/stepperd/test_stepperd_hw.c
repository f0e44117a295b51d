/*
 * test_stepperd_hw.c - stepperd's libgpiod path and what it refuses before
 * it starts:
 *  - on a gpio-sim chip the test creates (never a chip that drives
 *    hardware), the lines are opened through gpio_port_open_hw, the outputs
 *    read back and the limit inputs driven; here the kernel has no gpio-sim
 *    (nor configfs), so the case is skipped with the reason printed;
 *  - gpio_port_open_hw on a missing chip fails with a message naming the
 *    chip and the fix, and stepperd with gpio = hw exits 1 with it;
 *  - virtual without rigsim: exit 1 after stepperd.attach_timeout_s,
 *    naming rigsim; SIGTERM while it waits: exit 0 (a stop, not a failure);
 *  - configuration errors exit 2 as "stepperd: FILE:LINE: key: problem"
 *    (schema) or "stepperd: FILE: key: problem" (cross-key), --set errors
 *    name the override; --help and --dump-config exit 0.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "drivers/stepper/gpio_port.h"
#include "tests/stepperd/gpio_sim.h"
#include "tests/stepperd/sd_rig.h"
#include "tests/testutil.h"

static char out[1 << 16];

static int run(const char *const *argv)
{
	int st = sd_run_stepperd(argv, 20, out, sizeof out);
	return st >= 0 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The libgpiod lines on a gpio-sim chip the test makes (never on a chip
 * that drives hardware: a rig PC's gpiochip0 carries the stepper and
 * more): outputs at their initial levels, then every pattern of STEP, DIR
 * and ENABLE read back through the chip's sysfs; the limit inputs, active
 * low, follow the pulls the test applies. */
static void test_gpio_sim_lines(void **state)
{
	(void)state;
	struct gpio_sim sim;
	char why[512];
	if (gpio_sim_create(&sim, 8, why, sizeof why) < 0) {
		printf("SKIP: the libgpiod lines cannot be exercised here: %s\n", why);
		skip();
	}
	struct gpio_hw_cfg cfg = { .step = 0, .dir = 1, .enable = 2, .limit_lower = 3,
				   .limit_upper = 4, .limits_active_low = true,
				   .limits_bias = GPIO_BIAS_PULL_UP, .initial_out = GPIO_OUT_ENABLE };
	snprintf(cfg.chip, sizeof cfg.chip, "%s", sim.chip_path);
	struct gpio_port p;
	char err[GPIO_ERR_MAX];
	if (gpio_port_open_hw(&p, &cfg, "rtrig-test", err) < 0) {
		gpio_sim_destroy(&sim);
		fail_msg("%s", err);
	}
	assert_non_null(strstr(p.desc, "limits bias pull-up"));
	int bad = 0;
	bad += gpio_sim_value(&sim, 0) != 0 || gpio_sim_value(&sim, 1) != 0 ||
	       gpio_sim_value(&sim, 2) != 1;
	for (uint32_t i = 0; i < 64; i++) {
		uint32_t o = i & 7u;
		bad += gpio_port_set(&p, o, 0) != 0;
		for (unsigned l = 0; l < 3; l++)
			bad += gpio_sim_value(&sim, l) != (int)((o >> l) & 1u);
	}
	/* limits: pulled up (the bias) = open; pulled down = hit */
	uint32_t in = 0xff;
	bad += gpio_port_get(&p, &in) != 0 || in != 0;
	bad += gpio_sim_pull(&sim, 3, false) != 0;
	bad += gpio_port_get(&p, &in) != 0 || in != GPIO_IN_LIMIT_LOWER;
	bad += gpio_sim_pull(&sim, 4, false) != 0 || gpio_sim_pull(&sim, 3, true) != 0;
	bad += gpio_port_get(&p, &in) != 0 || in != GPIO_IN_LIMIT_UPPER;
	gpio_port_close(&p);
	gpio_sim_destroy(&sim);
	assert_int_equal(bad, 0);
}

static void test_missing_chip_is_a_clear_error(void **state)
{
	(void)state;
	struct gpio_hw_cfg cfg = { .step = 17, .dir = 27, .enable = 22, .limit_lower = 23,
				   .limit_upper = 24 };
	snprintf(cfg.chip, sizeof cfg.chip, "gpiochip-rtrig-absent");
	struct gpio_port p;
	char err[GPIO_ERR_MAX];
	assert_int_equal(gpio_port_open_hw(&p, &cfg, "rtrig-test", err), -1);
	printf("%s\n", err);
	assert_non_null(strstr(err, "GPIO chip \"gpiochip-rtrig-absent\": cannot open"));
	assert_non_null(strstr(err, "/dev/gpiochip"));

	const char *inst = tu_instance("hw");
	tu_cleanup_channel(inst, CH_STEPPER);
	char set[64];
	snprintf(set, sizeof set, "bus.instance=%s", inst);
	const char *argv[] = { "-c", "config/sim.ini", "--set", "stepperd.gpio=hw", "--set",
			       "stepperd.chip=gpiochip-rtrig-absent", "--set", set, NULL };
	int rc = run(argv);
	printf("stepperd (gpio=hw): exit %d: %s", rc, out);
	assert_int_equal(rc, 1);
	assert_non_null(strstr(out, "stepperd: GPIO chip \"gpiochip-rtrig-absent\": cannot open"));
	assert_non_null(strstr(out, "/dev/gpiochip"));
	/* it never created its channel */
	assert_null(bus_reader_open(inst, CH_STEPPER, CH_TYPE_STEPPER, sizeof(struct ch_stepper_rec),
				    BUS_FROM_HEAD));
	assert_int_equal(errno, ENOENT);
}

static void test_virtual_without_rigsim_names_it(void **state)
{
	(void)state;
	const char *inst = tu_instance("norig");
	tu_cleanup_channel(inst, "gpio-out");
	char set[64];
	snprintf(set, sizeof set, "bus.instance=%s", inst);
	const char *argv[] = { "-c", "config/sim.ini", "--set", "stepperd.gpio=virtual", "--set",
			       set, "--set", "stepperd.attach_timeout_s=0.3", NULL };
	int rc = run(argv);
	printf("exit %d: %s", rc, out);
	assert_int_equal(rc, 1);
	assert_non_null(strstr(out, "start rigsim first"));
	assert_non_null(strstr(out, "stepperd.attach_timeout_s"));

	/* stopped while it waits: a stop asked for, exit 0 */
	char logp[96];
	snprintf(logp, sizeof logp, "/tmp/sd-stop.%d.log", (int)getpid());
	const char *args[] = { STEPPERD_BIN, "-c", "config/sim.ini", "--set", "stepperd.gpio=virtual",
			       "--set", set, "--set", "stepperd.attach_timeout_s=30", NULL };
	const struct tu_spawn_opts o = { .log_path = logp };
	pid_t pid = tu_spawn(args, &o, NULL);
	assert_true(tu_file_has(logp, "stepperd", "waiting up to 30.0 s", 5000));
	assert_int_equal(kill(pid, SIGTERM), 0);
	int st = tu_wait_child(pid, 5000);
	const char *log = tu_file_text(logp);
	if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
		fail_msg("stepperd stopped while waiting: status 0x%x:\n%s", st, log);
	assert_non_null(strstr(log, "stepperd: stopped after "));
	assert_non_null(strstr(log, "nothing was started"));
	unlink(logp);
}

static char path[96];

static const char *write_ini(const char *text)
{
	snprintf(path, sizeof path, "/tmp/sd-cfg.%d.ini", (int)getpid());
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(text, f);
	assert_int_equal(fclose(f), 0);
	return path;
}

static void expect_exit2(const char *const *argv, const char *want)
{
	int rc = run(argv);
	if (rc != 2 || !strstr(out, want))
		fail_msg("exit %d, output:\n%s(expected exit 2 and \"%s\")", rc, out, want);
}

static void test_config_errors_exit_2(void **state)
{
	(void)state;
	const struct {
		const char *ini, *msg; /* msg after "stepperd: FILE" */
	} cases[] = {
		{ "[stepperd]\ntick_s = 1\n", ":2: stepperd.tick_s: expected a number in" },
		{ "[stepperd]\n\nbogus = 1\n", ":3: stepperd.bogus: unknown key in [stepperd]" },
		{ "[stepperd]\ngpio = parallel\n", ":2: stepperd.gpio:" },
		{ "[stepperd]\nv_max_m_s = 0.01\n",
		  ":2: stepperd.v_max_m_s: speed limit needs more steps per second" },
		{ "[stepperd]\ncapacity = 1000\n", ":2: stepperd.capacity: must be a power of two" },
		{ "[stepperd]\nlimits_bias = up\n", ":2: stepperd.limits_bias: expected one of auto, "
						       "pull-up, pull-down, disable, as-is" },
		{ "[stepperd]\nlimits_bias = pull-down\n",
		  ":2: stepperd.limits_bias: pull-down with "
		  "stepperd.limits_active_low = true: an open switch would read hit" },
		{ "[stepperd]\nlimits_active_low = false\nlimits_bias = pull-up\n",
		  ":3: stepperd.limits_bias: pull-up with "
		  "stepperd.limits_active_low = false: an open switch would read hit" },
		{ "[rock]\nmu = -1\n", ":2: rock.mu: expected a number in" },
		{ "[bus]\ngroup = nosuchgroup-sd\n", ": bus.group: no group \"nosuchgroup-sd\"" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		const char *argv[] = { "-c", write_ini(cases[i].ini), NULL };
		char want[300];
		snprintf(want, sizeof want, "stepperd: %s%s", path, cases[i].msg);
		expect_exit2(argv, want);
	}
	unlink(path);
	const char *set[] = { "-c", "config/sim.ini", "--set", "stepperd.priority=0", NULL };
	expect_exit2(set, "stepperd: --set stepperd.priority:");
	const char *none[] = { NULL };
	expect_exit2(none, "stepperd: -c FILE is required");
	const char *extra[] = { "-c", "config/sim.ini", "stray", NULL };
	expect_exit2(extra, "unexpected argument \"stray\"");
	const char *help[] = { "--help", NULL };
	assert_int_equal(run(help), 0);
	assert_non_null(strstr(out, "usage: stepperd -c FILE"));
	const char *dump[] = { "-c", "config/sim.ini", "--dump-config", "--set",
			       "stepperd.v_max_m_s=0.0015", NULL };
	assert_int_equal(run(dump), 0);
	assert_non_null(strstr(out, "[stepperd]"));
	assert_non_null(strstr(out, "v_max_m_s = 0.0015"));
	/* the bias follows the polarity by default (an active-high file without
	 * the key still loads), and the virtual chip has none to contradict */
	const char *high[] = { "-c", "config/rig.ini", "--dump-config", "--set",
			       "stepperd.limits_active_low=false", NULL };
	assert_int_equal(run(high), 0);
	assert_non_null(strstr(out, "limits_bias = auto"));
	const char *virt[] = { "-c", "config/sim.ini", "--dump-config", "--set",
			       "stepperd.limits_bias=pull-down", NULL };
	assert_int_equal(run(virt), 0);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_gpio_sim_lines),
		cmocka_unit_test(test_missing_chip_is_a_clear_error),
		cmocka_unit_test(test_virtual_without_rigsim_names_it),
		cmocka_unit_test(test_config_errors_exit_2),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
