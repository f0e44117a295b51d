/*
 * test_rtloopd_steady.c - the steady cycle of the rtloop daemon touches no
 * new page and no heap, measured over 12 s of WOB and feedback control with
 * every telemetry stage on, while the control socket is used (mode changes,
 * set points, parameter changes, e-stop and reset: every request path of
 * the cycle):
 *  - page faults: the control thread's own minor and major fault counts
 *    (/proc/<pid>/task/<tid>/stat, the counters RUSAGE_THREAD reports)
 *    read from outside before and after: no change;
 *  - heap calls: rtloop built with every heap function interposed
 *    (rtd_alloc_count.c) counts the calls made on the control thread over
 *    its whole life, reported at exit: zero (and the process as a whole
 *    made some, so the counter works).
 * Sanitizer builds cannot lock memory and bring their own allocator: the
 * test skips there and says why.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/rtloopd/rtd_harness.h"
#include "tests/testutil.h"

#ifndef RTLOOP_ALLOC_BIN
#define RTLOOP_ALLOC_BIN "build/tests/rtloop-alloccount"
#endif

static struct rtd H;

static int teardown(void **state)
{
	(void)state;
	rtd_end(&H);
	return 0;
}

/* minflt, majflt of a task: fields 10 and 12 of its stat line. */
static int faults(pid_t pid, pid_t tid, unsigned long long *minflt, unsigned long long *majflt)
{
	char path[96], line[1024];
	if (tid > 0)
		snprintf(path, sizeof path, "/proc/%d/task/%d/stat", (int)pid, (int)tid);
	else
		snprintf(path, sizeof path, "/proc/%d/stat", (int)pid);
	FILE *f = fopen(path, "r");
	if (!f)
		return -1;
	char *ok = fgets(line, sizeof line, f);
	fclose(f);
	char *p = ok ? strrchr(line, ')') : NULL;
	if (!p)
		return -1;
	/* after ")": state ppid pgrp session tty tpgid flags minflt cminflt majflt */
	return sscanf(p + 1, " %*c %*d %*d %*d %*d %*d %*u %llu %*u %llu", minflt, majflt) == 2 ? 0
													: -1;
}

static void test_steady_cycle_no_faults_no_heap(void **state)
{
	(void)state;
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
	print_message("skipped: a sanitizer build cannot lock memory (its shadow is terabytes) and "
		      "replaces the allocator; run the normal build (make check)\n");
	skip();
#endif
	char report[96];
	snprintf(report, sizeof report, "/tmp/rtd-alloc.%d", (int)getpid());
	unlink(report);
	setenv("RTLOOP_ALLOC_REPORT", report, 1);
	rtd_rtloop_bin = RTLOOP_ALLOC_BIN;
	const char *sets[] = {
		"telemetry.hold=true",	       "telemetry.delay=direct",
		"telemetry.delay_s=0.3",       "telemetry.axial_delay=direct",
		"telemetry.axial_delay_s=0.05", "telemetry.omega2_quant=true",
		"telemetry.domega2_quant=true", "control.feedback_k_n_s2_per_rad=-0.2",
		"safety.sss_window_s=2",
	};
	rtd_start(&H, "steady", 0.001 + 40e-6, 0.001, sets, sizeof sets / sizeof sets[0]);
	unsetenv("RTLOOP_ALLOC_REPORT");
	H.rock_rate_m_s = 1e-5;
	rtd_ok(&H, "set wob_n=40");
	rtd_ok(&H, "mode wob");
	rtd_run(&H, 1.0);
	rtd_ok(&H, "mode feedback");
	rtd_run(&H, 1.0);
	const char *st = rtd_ok(&H, "status");
	const char *t = strstr(st, "rt_tid=");
	assert_non_null(t);
	pid_t tid = (pid_t)atoi(t + 7);
	assert_true(tid > 0);
	assert_non_null(strstr(st, "memlock=yes"));
	unsigned long long min0, maj0, pmin0, pmaj0, min1, maj1, pmin1, pmaj1;
	assert_int_equal(faults(H.pid, tid, &min0, &maj0), 0);
	assert_int_equal(faults(H.pid, 0, &pmin0, &pmaj0), 0);
	uint64_t n0 = H.nctl;
	int64_t t0 = bus_now_ns();
	const char *script[] = {
		"status", "set wob_n=45", "latency", "mode wob", "get", "set top_rpm=90",
		"set control.wob_kp_m_s_per_n=1.8e-5", "mode feedback", "estop", "status", "reset",
		"mode wob",
	};
	for (size_t i = 0; i < sizeof script / sizeof script[0]; i++) {
		const char *r = rtd_request(&H, script[i]);
		if (!strcmp(script[i], "reset") && strncmp(r, "ok", 2)) { /* sequence still running */
			rtd_run(&H, 4.0);
			r = rtd_request(&H, script[i]);
		}
		if (strncmp(r, "ok", 2))
			print_error("%s -> %s\n", script[i], r);
		assert_true(!strncmp(r, "ok", 2));
		rtd_run(&H, 12.0 / (double)(sizeof script / sizeof script[0]));
	}
	assert_int_equal(faults(H.pid, tid, &min1, &maj1), 0);
	assert_int_equal(faults(H.pid, 0, &pmin1, &pmaj1), 0);
	double span = (double)(bus_now_ns() - t0) * 1e-9;
	uint64_t cycles = H.nctl - n0;
	print_message("control thread over %.1f s (%llu cycles): %llu minor, %llu major faults; "
		      "whole process: %llu minor, %llu major\n", span, (unsigned long long)cycles,
		      min1 - min0, maj1 - maj0, pmin1 - pmin0, pmaj1 - pmaj0);
	assert_true(span >= 10.0);
	assert_true(cycles >= 10000);
	assert_true(min1 == min0);
	assert_true(maj1 == maj0);
	assert_int_equal(rtd_stop(&H, 15), 0);
	FILE *f = fopen(report, "r");
	assert_non_null(f);
	int interposed = -1;
	unsigned long rt_calls = 1, all_calls = 0;
	assert_int_equal(fscanf(f, "interposed=%d rt_heap_calls=%lu all_heap_calls=%lu", &interposed,
				&rt_calls, &all_calls), 3);
	fclose(f);
	unlink(report);
	print_message("heap calls: %lu on the control thread, %lu in the whole process\n", rt_calls,
		      all_calls);
	assert_int_equal(interposed, 1);
	assert_true(all_calls > 0);
	assert_int_equal(rt_calls, 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_steady_cycle_no_faults_no_heap, teardown),
	};
	tu_filter_from_env();
	rtd_realtime(60);
	return cmocka_run_group_tests(tests, NULL, NULL);
}
