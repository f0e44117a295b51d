/*
 * test_rtloopd_config.c - what rtloop refuses before it starts, and how it
 * starts without real-time privilege:
 *  - configuration errors exit 2 with "rtloop: FILE:LINE: section.key:
 *    problem" (schema errors) or "rtloop: FILE: ..." (cross-field), for
 *    rtloop's own sections and for the plant's and the controller's (the
 *    whole file is validated; their valid keys are accepted); --set errors
 *    name the override; usage errors exit 2;
 *  - the staleness windows: by default three of the device's nominal
 *    periods plus rtloop.stale_margin_s, each channel its own; a period
 *    changed moves its window; an explicit window is taken as given;
 *  - missing device channels: exit 1 after rtloop.attach_timeout_s with a
 *    message naming each channel and the fix; SIGTERM while it waits is a
 *    stop, not a failure: exit 0, saying what was still missing;
 *  - run as an unprivileged user (nobody): it says once that it runs
 *    degraded and why, and runs (status says so); with
 *    rtloop.refuse_degraded it exits 2 with the reason;
 *  - the latency test runs and prints its summary in cyclictest's terms.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "rtloop/rtloop_config.h"
#include "tests/rtloopd/rtd_harness.h"
#include "tests/testutil.h"

#ifndef RIGSIM_BIN
#define RIGSIM_BIN "build/bin/rigsim"
#endif
#define NOBODY 65534

static char out[1 << 16];
static char path[96];

static const char *write_ini(const char *text)
{
	snprintf(path, sizeof path, "/tmp/rtd-cfg.%d.ini", (int)getpid());
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(text, f);
	assert_int_equal(fclose(f), 0);
	return path;
}

static int run(const char *const *argv)
{
	int st = rtd_run_rtloop(argv, (uid_t)-1, 0, 20, out, sizeof out);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void expect_refusal(const char *ini, const char *msg)
{
	const char *argv[] = { "-c", write_ini(ini), NULL };
	int rc = run(argv);
	char want[300];
	snprintf(want, sizeof want, "rtloop: %s", msg);
	if (rc != 2 || !strstr(out, want))
		print_error("config:\n%s---\nexit %d, output:\n%s(expected \"%s\")\n", ini, rc, out, want);
	assert_int_equal(rc, 2);
	assert_non_null(strstr(out, want));
	unlink(path);
}

static void test_config_errors_exit_2_with_file_and_line(void **state)
{
	(void)state;
	char msg[256];
	const struct {
		const char *ini, *msg; /* msg after "rtloop: FILE" */
	} cases[] = {
		{ "[rtloop]\npriority = 200\n", ":2: rtloop.priority: expected an integer in 1..99" },
		{ "[rtloop]\n\nbogus = 1\n", ":3: rtloop.bogus: unknown key in [rtloop]" },
		{ "[bus]\ncmd_capacity = many\n", ":2: bus.cmd_capacity: expected an integer" },
		{ "[rtloop]\ncpu = 1\ncpu = 2\n", ":3: rtloop.cpu: duplicate key" },
		{ "[rock]\nmu = -1\n", ":2: rock.mu: expected a number in 0..100" },
		{ "[control]\nwob_kp_m_s_per_n = 2\n", ":2: control.wob_kp_m_s_per_n: expected" },
		{ "[rtlop]\npriority = 1\n", ":1: [rtlop]: unknown section" }, /* at its header */
		{ "[control]\nwob_min_n = 200\n", ":2: control.wob_min_n: must be below control.wob_max_n" },
		{ "[bus]\ncmd_capacity = 1000\n", ":2: bus.cmd_capacity: 1000 is not a power of two" },
		{ "[rtloop]\nsocket_group = nosuchgroup-rtd\n",
		  ": rtloop.socket_group: no group \"nosuchgroup-rtd\"" },
		{ "[rtloop]\nsocket_path = relative.sock\n", ":2: rtloop.socket_path: \"relative.sock\" is "
							     "not an absolute path" },
		{ "[rtloop]\nloadcell_stale_s = 0.0001\n", ":2: rtloop.loadcell_stale_s: a window of" },
		{ "[bus]\nring_s = 20\n[control]\nperiod_s = 0.00001\n",
		  ": bus.ring_s: 20 s at control.period_s = 1e-05 s is 2000000 records, more than a "
		  "ring's 1048576 slots: shorten bus.ring_s" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		snprintf(msg, sizeof msg, "/tmp/rtd-cfg.%d.ini%s", (int)getpid(), cases[i].msg);
		expect_refusal(cases[i].ini, msg);
	}
	/* --set, usage, a missing file */
	const char *a1[] = { "-c", "config/sim.ini", "--set", "rtloop.cpu=abc", NULL };
	assert_int_equal(run(a1), 2);
	assert_non_null(strstr(out, "rtloop: --set rtloop.cpu: expected an integer"));
	const char *a2[] = { NULL };
	assert_int_equal(run(a2), 2);
	assert_non_null(strstr(out, "rtloop: -c FILE is required"));
	const char *a3[] = { "-c", "/nonexistent/rig.ini", NULL };
	assert_int_equal(run(a3), 2);
	assert_non_null(strstr(out, "rtloop: /nonexistent/rig.ini: cannot open"));
	const char *a4[] = { "-c", "config/sim.ini", "--bogus", NULL };
	assert_int_equal(run(a4), 2);
	const char *a5[] = { "--dump-config", NULL };
	assert_int_equal(run(a5), 0);
	assert_non_null(strstr(out, "[rtloop]"));
	assert_non_null(strstr(out, "[bus]"));
	assert_non_null(strstr(out, "[rock]"));
	assert_non_null(strstr(out, "[safety]"));
}

static void test_missing_channels_time_out(void **state)
{
	(void)state;
	char inst[80], ini[512];
	snprintf(inst, sizeof inst, "%s", tu_instance("nochan"));
	/* every program's sections are accepted: the plant's keys too */
	snprintf(ini, sizeof ini,
		 "[rock]\nmu = 0.08\n[control]\nwob_setpoint_n = 40\n[rtloop]\nattach_timeout_s = "
		 "0.3\nsocket_path = /tmp/rtd-none.sock\n[bus]\ninstance = %s\n",
		 inst);
	const char *argv[] = { "-c", write_ini(ini), NULL };
	int64_t t0 = bus_now_ns();
	assert_int_equal(run(argv), 1);
	double took = (double)(bus_now_ns() - t0) * 1e-9;
	unlink(path);
	assert_true(took >= 0.3 && took < 5);
	assert_non_null(strstr(out, "rtloop: waiting up to 0.3 s for the device channels"));
	assert_non_null(strstr(out, "no writer for: xbee (xbeed) servo (servod) loadcell (loadcelld) "
				    "stepper (stepperd)"));
	assert_non_null(strstr(out, "raise rtloop.attach_timeout_s"));

	/* stopped while it waits (systemctl stop during bring-up): not a
	 * failure, exit 0, saying what it still waited for */
	snprintf(ini, sizeof ini,
		 "[rtloop]\nattach_timeout_s = 30\nsocket_path = /tmp/rtd-none.sock\n[bus]\n"
		 "instance = %s\n",
		 inst);
	char logp[96];
	snprintf(logp, sizeof logp, "/tmp/rtd-stop.%d.log", (int)getpid());
	const char *args[] = { rtd_rtloop_bin, "-c", write_ini(ini), NULL };
	const struct tu_spawn_opts o = { .log_path = logp };
	pid_t pid = tu_spawn(args, &o, NULL);
	assert_true(tu_file_has(logp, "rtloop", "waiting up to 30.0 s", 5000));
	assert_int_equal(kill(pid, SIGTERM), 0);
	int st = tu_wait_child(pid, 5000);
	unlink(path);
	const char *log = tu_file_text(logp);
	if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
		fail_msg("rtloop stopped while waiting: status 0x%x:\n%s", st, log);
	assert_non_null(strstr(log, "rtloop: stopped after "));
	assert_non_null(strstr(log, "of waiting for: xbee (xbeed)"));
	assert_non_null(strstr(log, "nothing was started"));
	unlink(logp);
}

static struct rtd H;

static int teardown(void **state)
{
	(void)state;
	rtd_end(&H);
	return 0;
}

static int count(const char *hay, const char *needle)
{
	int n = 0;
	for (const char *p = hay; (p = strstr(p, needle)); p++)
		n++;
	return n;
}

/* The cmd and ctl rings hold bus.ring_s (4 s) at the control period: at
 * 1 kHz 4096 slots each (cmd raised from its least 1024), at 10 kHz 65536;
 * with ring_s = 0 the capacities alone. */
static void test_rings_hold_ring_s_at_the_control_period(void **state)
{
	(void)state;
	const struct {
		const char *sets[2];
		size_t nsets;
		unsigned cmd, ctl;
		const char *log;
	} cases[] = {
		{ { NULL }, 0, 4096, 4096, "rtloop: rings: cmd 4096 records, ctl 4096 records (4.10 s, 4.10 s" },
		{ { "control.period_s=0.0001" }, 1, 65536, 65536,
		  "rtloop: rings: cmd 65536 records, ctl 65536 records (6.55 s, 6.55 s" },
		{ { "bus.ring_s=0" }, 1, 1024, 4096,
		  "rtloop: rings: cmd 1024 records, ctl 4096 records (1.02 s, 4.10 s" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char tag[16];
		snprintf(tag, sizeof tag, "ring%zu", i); /* an instance each */
		rtd_start(&H, tag, 0.001, 0.002, cases[i].sets, cases[i].nsets);
		rtd_run(&H, 0.2);
		const char *err = rtd_stderr(&H);
		if (!strstr(err, cases[i].log))
			print_error("no \"%s\" in rtloop's log:\n%s\n", cases[i].log, err);
		assert_non_null(strstr(err, cases[i].log));
		assert_int_equal(bus_reader_capacity(H.cmd_r), cases[i].cmd);
		assert_int_equal(bus_reader_capacity(H.ctl_r), cases[i].ctl);
		assert_int_equal(rtd_stop(&H, 15), 0);
		rtd_end(&H);
	}
}

static void test_unprivileged_runs_degraded_or_refuses(void **state)
{
	(void)state;
	if (geteuid() != 0) {
		print_message("skipped: needs root to run rtloop as another uid\n");
		skip();
	}
	rtd_start_as(&H, "degr", 0.001, 0.002, NULL, 0, NOBODY, NOBODY);
	rtd_run(&H, 0.3);
	const char *err = rtd_stderr(&H);
	assert_int_equal(count(err, "running DEGRADED"), 1);
	assert_non_null(strstr(err, "no real-time privilege"));
	const char *st = rtd_ok(&H, "status");
	assert_non_null(strstr(st, "rt=degraded"));
	assert_true(!(H.ctl.rt_flags & CH_RT_FIFO));
	assert_true(H.nctl > 100); /* and it runs */
	assert_int_equal(rtd_stop(&H, 15), 0);
	rtd_end(&H);

	const char *sets[] = { "rtloop.refuse_degraded=true" };
	rtd_channels(&H, "refuse", 0.001, 0.002, NOBODY);
	char s1[64], s2[64];
	snprintf(s1, sizeof s1, "bus.instance=%s", H.inst);
	snprintf(s2, sizeof s2, "rtloop.socket_path=/tmp/rtd-refuse.%d.sock", (int)getpid());
	const char *argv[] = { "-c", "config/sim.ini", "--set", sets[0], "--set", s1, "--set", s2, NULL };
	int st2 = rtd_run_rtloop(argv, NOBODY, NOBODY, 20, out, sizeof out);
	assert_true(WIFEXITED(st2));
	assert_int_equal(WEXITSTATUS(st2), 2);
	assert_non_null(strstr(out, "rtloop: refusing to run degraded (rtloop.refuse_degraded)"));
	assert_non_null(strstr(out, "no real-time privilege"));
}

static void test_latency_test_prints_its_summary(void **state)
{
	(void)state;
	const char *argv[] = { "--latency-test", "--duration", "1.5", "--period-us", "1000", NULL };
	int rc = run(argv);
	if (rc != 0)
		tu_print_text(stderr, out);
	assert_int_equal(rc, 0);
	const char *want[] = { "# Histogram", "# Total: 000001500", "# Min Latencies: ",
			       "# Avg Latencies: ", "# Max Latencies: ", "# Histogram Overflows: ",
			       "T: 0 (", "latency_us min=", "p99.9=", "compute_us min=", " p99=",
			       "inputs: built-in" };
	for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
		if (!strstr(out, want[i]))
			print_error("no \"%s\" in:\n%s", want[i], out);
		assert_non_null(strstr(out, want[i]));
	}
	/* on a CSV written by the offline simulator (its defaults: rigsim does
	 * not know rtloop's sections of config/sim.ini) */
	char csv[96], cmd[512];
	snprintf(csv, sizeof csv, "/tmp/rtd-run.%d.csv", (int)getpid());
	snprintf(cmd, sizeof cmd, "%s --offline --scenario config/scenarios/stickslip.scn --out %s "
		 ">/dev/null", RIGSIM_BIN, csv);
	assert_int_equal(system(cmd), 0);
	const char *rep[] = { "--latency-test", "--duration", "0.5", "--inputs", csv, NULL };
	rc = run(rep);
	unlink(csv);
	if (rc != 0)
		tu_print_text(stderr, out);
	assert_int_equal(rc, 0);
	assert_non_null(strstr(out, "# inputs: /tmp/rtd-run."));
	assert_non_null(strstr(out, "# Total: 000000500"));
	/* and a file that is not one: an input error, exit 2 */
	const char *bad[] = { "--latency-test", "--duration", "0.2", "--inputs", "config/sim.ini", NULL };
	assert_int_equal(run(bad), 2);
	assert_non_null(strstr(out, "no column"));
}

static void test_default_staleness_windows(void **state)
{
	(void)state;
	static struct rtl_config c;
	char err[CFG_ERR_MAX];
	/* the shipped file leaves every window at 0: the default rule */
	assert_int_equal(rtl_config_load(&c, "config/sim.ini", NULL, 0, err), 0);
	const double margin = c.off.rtl.rt.stale_margin_s;
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++) {
		assert_true(c.off.rtl.rt.stale_s[ch] == 0);
		int64_t want = llround((3 * c.off.rtl.rt.period_s[ch] + margin) * 1e9);
		print_message("%s: window %.1f ms (period %g s)\n", ctl_chan_name((enum ctl_chan)ch),
			      (double)c.window_ns[ch] * 1e-6, c.off.rtl.rt.period_s[ch]);
		assert_int_equal(c.window_ns[ch], want);
	}
	/* the xbee's 10 ms samples: 40 ms; the 1 kHz devices: 13 ms */
	assert_int_equal(c.window_ns[CTL_CHAN_XBEE], 40000000);
	assert_int_equal(c.window_ns[CTL_CHAN_SERVO], 13000000);
	const char *ov[] = { "rtloop.xbee_period_s=0.02", "rtloop.servo_stale_s=0.5",
			     "rtloop.stale_margin_s=0.002" };
	assert_int_equal(rtl_config_load(&c, "config/sim.ini", ov, 3, err), 0);
	assert_int_equal(c.window_ns[CTL_CHAN_XBEE], 62000000);
	assert_int_equal(c.window_ns[CTL_CHAN_SERVO], 500000000);
	assert_int_equal(c.window_ns[CTL_CHAN_LOADCELL], 5000000);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_config_errors_exit_2_with_file_and_line),
		cmocka_unit_test(test_default_staleness_windows),
		cmocka_unit_test(test_missing_channels_time_out),
		cmocka_unit_test_teardown(test_rings_hold_ring_s_at_the_control_period, teardown),
		cmocka_unit_test_teardown(test_unprivileged_runs_degraded_or_refuses, teardown),
		cmocka_unit_test(test_latency_test_prints_its_summary),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
