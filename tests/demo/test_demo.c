/*
 * test_demo.c - a shorter `make demo` (mk/demo.sh with a 30 s WOB phase and
 * a 60 s feedback phase instead of mitigation.scn's 60 + 60): the whole
 * emulated rig comes up, rigtune's design is applied, stick-slip is present
 * under WOB control (the phase's SSS, the mean of its 5 s windows, above
 * 0.8) and the feedback removes it (the phase's SSS, the mean of its
 * windows, those across the switch included, below 0.2, and its last
 * window's too), no trip, every process alive throughout and stopping
 * with status 0, the recording complete (no record lost, no writer dead or
 * restarted; no gap longer than the widened windows), the plots written,
 * and the whole of it within the scenario's 90 s plus a minute (make demo's
 * "about three minutes" for its 120 s); and a demo whose process dies at
 * start fails with status 1 naming that process and its log (which says
 * why), leaving no process and no shared-memory segment behind.
 *
 * The staleness windows are widened to 0.1 s (DEMO_SETS) as in tests/rig:
 * this shared 2-core VM's hiccups are not the demo's subject.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "tests/testutil.h"

#define SCENARIO "0 phase wob\n0 set wob_n=50 top_rpm=100\n0 mode wob\n" \
		 "30 phase feedback\n30 mode feedback\n90 end\n"

/* The table row of phase name: its sss (5th column), sss_e (6th) and
 * trips (last). */
static void row(const char *out, const char *name, double *sss, double *sss_e, int *trips)
{
	char key[64];
	snprintf(key, sizeof key, "\n%s ", name);
	const char *p = strstr(strstr(out, "live run by phase"), key);
	if (!p)
		fail_msg("no row \"%s\" in the demo's table:\n%s", name, out);
	char line[512];
	const char *e = strchr(p + 1, '\n');
	size_t n = e ? (size_t)(e - p - 1) : strlen(p + 1);
	memcpy(line, p + 1, n < sizeof line ? n : sizeof line - 1);
	line[n < sizeof line ? n : sizeof line - 1] = 0;
	char *tok[32];
	int nt = 0;
	for (char *t = strtok(line, " "); t && nt < 32; t = strtok(NULL, " "))
		tok[nt++] = t;
	assert_true(nt >= 15);
	*sss = strtod(tok[4], NULL);
	*sss_e = strtod(tok[5], NULL);
	*trips = atoi(tok[nt - 1]);
}

static void test_short_demo(void **state)
{
	(void)state;
	char dir[128], scn[192], cmd[1024];
	snprintf(dir, sizeof dir, "/tmp/rtrig-demo.%d", (int)getpid());
	snprintf(scn, sizeof scn, "%s.scn", dir);
	FILE *f = fopen(scn, "w");
	assert_non_null(f);
	fputs(SCENARIO, f);
	fclose(f);
	snprintf(cmd, sizeof cmd,
		 "DEMO_SCENARIO=%s DEMO_SETS='rtloop.xbee_stale_s=0.1 rtloop.servo_stale_s=0.1 "
		 "rtloop.loadcell_stale_s=0.1 rtloop.stepper_stale_s=0.1 loadcelld.stale_s=0.1 "
		 "xbeed.no_data_s=0.1 stepperd.cmd_stale_s=0.1 servod.cmd_stale_s=0.1 "
		 "safety.stall_trip_s=0.1' "
		 "bash mk/demo.sh %s %s 2>&1",
		 scn, DEMO_BIN, dir);
	int st;
	int64_t t0 = tu_mono_ns();
	char *out = tu_run(cmd, &st);
	double took_s = (double)(tu_mono_ns() - t0) * 1e-9;
	tu_print_text(stdout, out);
	print_message("the short demo took %.1f s (its scenario 90 s)\n", took_s);
	assert_int_equal(st, 0);
	assert_true(took_s < 90 + 60);
	double wob_sss, wob_e, fb_sss, fb_e;
	int wob_trips, fb_trips;
	row(out, "wob", &wob_sss, &wob_e, &wob_trips);
	row(out, "feedback", &fb_sss, &fb_e, &fb_trips);
	print_message("SSS under WOB control %.3f (last window %.3f), with the feedback %.3f (last "
		      "window %.3f); trips %d, %d\n",
		      wob_sss, wob_e, fb_sss, fb_e, wob_trips, fb_trips);
	assert_true(wob_sss > 0.8);
	assert_true(fb_sss < 0.2);
	assert_true(fb_e < 0.2);
	assert_int_equal(wob_trips + fb_trips, 0);
	const char *rec = strstr(out, "demo: recording: 0 notes of lost records");
	assert_non_null(rec);
	const char *lg = strstr(rec, "(longest ");
	assert_non_null(lg);
	assert_true(strtod(lg + 9, NULL) < 0.1);
	const char *png[] = { "omega.png", "wob.png", "tob.png" };
	for (int i = 0; i < 3; i++) {
		char p[256];
		struct stat sb;
		snprintf(p, sizeof p, "%s/%s", dir, png[i]);
		if (stat(p, &sb) < 0 || sb.st_size < 1000)
			fail_msg("%s: missing or empty", p);
	}
	free(out);
	snprintf(cmd, sizeof cmd, "rm -rf %s %s", dir, scn);
	out = tu_run(cmd, &st);
	free(out);
}

/* Processes whose command line carries "bus.instance=<inst>". */
static int procs_left(const char *inst)
{
	char want[96];
	int wn = snprintf(want, sizeof want, "bus.instance=%s", inst);
	DIR *d = opendir("/proc");
	assert_non_null(d);
	int n = 0;
	for (struct dirent *e; (e = readdir(d));) {
		if (e->d_name[0] < '1' || e->d_name[0] > '9')
			continue;
		char p[300], buf[4096];
		snprintf(p, sizeof p, "/proc/%s/cmdline", e->d_name);
		FILE *f = fopen(p, "r");
		if (!f)
			continue; /* gone meanwhile */
		size_t len = fread(buf, 1, sizeof buf, f);
		fclose(f);
		for (size_t i = 0; i + (size_t)wn <= len; i++)
			if (!memcmp(buf + i, want, (size_t)wn) &&
			    (i + (size_t)wn == len || buf[i + (size_t)wn] == '\0')) {
				n++;
				break;
			}
	}
	closedir(d);
	return n;
}

/* True when a /dev/shm segment of the instance is left. */
static bool segments_left(const char *inst)
{
	DIR *d = opendir("/dev/shm");
	assert_non_null(d);
	bool left = false;
	size_t n = strlen(inst);
	for (struct dirent *e; (e = readdir(d));)
		left |= !strncmp(e->d_name, inst, n) && e->d_name[n] == '.';
	closedir(d);
	return left;
}

static void test_failed_process_named_with_its_log(void **state)
{
	(void)state;
	char dir[128], cmd[1024];
	snprintf(dir, sizeof dir, "/tmp/rtrig-demo-fail.%d", (int)getpid());
	/* stepperd on a GPIO chip that does not exist: it exits at start */
	snprintf(cmd, sizeof cmd,
		 "DEMO_SETS='stepperd.gpio=hw stepperd.chip=gpiochip-rtrig-absent' "
		 "bash mk/demo.sh %s %s 2>&1; echo \"exit=$?\"",
		 DEMO_BIN, dir);
	int st;
	char *out = tu_run(cmd, &st);
	tu_print_text(stdout, out);
	assert_non_null(strstr(out, "exit=1"));
	char want[512];
	snprintf(want, sizeof want, "demo: FAILED: stepperd died (log: %s/stepperd.log)", dir);
	assert_non_null(strstr(out, want));
	/* its log says why */
	char logp[256];
	snprintf(logp, sizeof logp, "%s/stepperd.log", dir);
	assert_non_null(strstr(tu_file_text(logp), "gpiochip-rtrig-absent"));
	/* the others stopped, their segments removed */
	const char *inst = strstr(out, "(instance ");
	assert_non_null(inst);
	char name[64] = "";
	assert_int_equal(sscanf(inst, "(instance %63[^,]", name), 1);
	assert_false(segments_left(name));
	assert_int_equal(procs_left(name), 0);
	free(out);
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	out = tu_run(cmd, &st);
	free(out);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_failed_process_named_with_its_log),
		cmocka_unit_test(test_short_demo),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
