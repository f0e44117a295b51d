/*
 * test_offline.c - the offline simulator (rigsim --offline): the scenario
 * reader's refusals, config/scenarios/stickslip.scn (developed stick-slip at
 * 100 RPM under WOB control, none at 300 RPM), byte-identical CSV for one
 * seed and a different one for another, live parameter changes, refused
 * events counted, and the program's exit status and messages.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/testutil.h"
#include "tools/rigsim/offline.h"

#ifndef RIGSIM_BIN
#error "RIGSIM_BIN must name the rigsim program"
#endif

static char path[64];

static const char *write_scn(const char *text)
{
	snprintf(path, sizeof path, "/tmp/test_offline.%d.scn", (int)getpid());
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	assert_true(fputs(text, f) >= 0);
	assert_int_equal(fclose(f), 0);
	return path;
}

static void expect_scn_refused(const char *text, int line, const char *why)
{
	struct scn s;
	char err[SCN_ERR_MAX];
	write_scn(text);
	assert_int_equal(scn_load(path, &s, err), -1);
	unlink(path);
	char prefix[96];
	if (line)
		snprintf(prefix, sizeof prefix, "%s:%d: ", path, line);
	else
		snprintf(prefix, sizeof prefix, "%s: ", path);
	if (strncmp(err, prefix, strlen(prefix)) || !strstr(err, why))
		fail_msg("\"%s\": want \"%s...%s\"", err, prefix, why);
}

static void test_scenario_reader(void **state)
{
	(void)state;
	struct scn s;
	char err[SCN_ERR_MAX];
	write_scn("# comment\n\n0 phase a\n0 set wob_n=50 top_rpm=120 feed_mm_s=0.5\n"
		  "0.5 mode wob   # trailing comment\n2 param control.wob_ramp_n_s=5\n"
		  "3 estop\n4 reset\n10 end\n");
	int rc = scn_load(path, &s, err);
	unlink(path);
	if (rc)
		fail_msg("%s", err);
	assert_int_equal(s.n, 9);
	assert_int_equal(s.ev[1].kind, SCN_WOB);
	assert_true(s.ev[1].value == 50);
	assert_int_equal(s.ev[2].kind, SCN_TOP_SPEED);
	assert_true(fabs(s.ev[2].value - 120 * 2 * M_PI / 60) < 1e-12);
	assert_true(fabs(s.ev[3].value - 0.5e-3) < 1e-15);
	assert_int_equal(s.ev[4].kind, SCN_MODE);
	assert_int_equal(s.ev[4].mode, CTL_MODE_WOB);
	assert_int_equal(s.ev[4].t_ns, 500000000);
	assert_string_equal(s.ev[5].text, "control.wob_ramp_n_s=5");
	assert_int_equal(s.end_ns, 10000000000ll);
	scn_free(&s);

	expect_scn_refused("1 mode wob\n0 end\n", 2, "before the previous event");
	expect_scn_refused("0 jump\n1 end\n", 1, "unknown verb \"jump\"");
	expect_scn_refused("0 mode fast\n1 end\n", 1, "mode: expected idle, open-loop");
	expect_scn_refused("0 set rpm=5\n1 end\n", 1, "unknown key \"rpm\"");
	expect_scn_refused("0 set wob_n=-1\n1 end\n", 1, "expected a number in 0..10000 N");
	expect_scn_refused("0 set wob_n\n1 end\n", 1, "expected key=value");
	expect_scn_refused("x mode wob\n1 end\n", 1, "expected a time in seconds");
	expect_scn_refused("-1 mode wob\n1 end\n", 1, "expected a time in seconds");
	expect_scn_refused("0 phase bad/name\n1 end\n", 1, "phase: expected a name");
	expect_scn_refused("0 param wob=1\n1 end\n", 1, "param: expected section.key=value");
	expect_scn_refused("0 estop now\n1 end\n", 1, "estop takes no argument");
	expect_scn_refused("1 end\n2 mode idle\n", 2, "event after `end`");
	expect_scn_refused("0 end\n", 1, "a scenario must last");
	expect_scn_refused("0 mode wob\n", 0, "no `end` event");
	expect_scn_refused("0 mode\x01 wob\n1 end\n", 1, "binary data (byte 0x01 at column 7)");
	char big[2100];
	memset(big, 'x', sizeof big);
	memcpy(big, "0 phase ", 8);
	big[sizeof big - 2] = '\n';
	big[sizeof big - 1] = '\0';
	expect_scn_refused(big, 1, "longer than the 1024 allowed");
	assert_int_equal(scn_load("/nonexistent.scn", &s, err), -1);
	assert_non_null(strstr(err, "/nonexistent.scn: cannot open"));
}

static struct offline_config cfg;

static void load_sim_ini(const char *const *ov, size_t nov)
{
	char err[CFG_ERR_MAX];
	if (offline_config_load(&cfg, "config/sim.ini", ov, nov, err) < 0)
		fail_msg("%s", err);
}

static void run_every(const char *scn_path, FILE *csv, unsigned decimate,
		      struct offline_result *r)
{
	struct scn s;
	char err[SCN_ERR_MAX > CFG_ERR_MAX ? SCN_ERR_MAX : CFG_ERR_MAX];
	if (scn_load(scn_path, &s, err) < 0)
		fail_msg("%s", err);
	struct offline_opts o = { .csv = csv, .decimate = decimate, .log = stderr };
	int rc = offline_run(&cfg, &s, &o, r, err);
	scn_free(&s);
	if (rc < 0)
		fail_msg("%s", err);
}

static void run(const char *scn_path, FILE *csv, struct offline_result *r)
{
	run_every(scn_path, csv, 1, r);
}

static void test_stickslip_scenario(void **state)
{
	(void)state;
	load_sim_ini(NULL, 0);
	static struct offline_result r;
	run("config/scenarios/stickslip.scn", NULL, &r);
	assert_int_equal(r.nphases, 4);
	assert_int_equal(r.refused, 0);
	assert_int_equal(r.trips, 0);
	const struct offline_phase *onset = &r.phases[0], *slow = &r.phases[1], *fast = &r.phases[3];
	assert_string_equal(onset->name, "onset");
	assert_string_equal(fast->name, "wob-300rpm");
	printf("100 RPM: sss %.3f (end %.3f, max %.3f), stuck %.2f s, reversed %.2f s, windup "
	       "%.1f deg, %llu contacts\n",
	       slow->sss.mean, slow->sss_end, slow->sss_max, slow->stuck_s, slow->reversed_s,
	       slow->windup_max_rad * 180 / M_PI, (unsigned long long)slow->stop_contacts);
	printf("300 RPM: sss %.3f (end %.3f, max %.3f), stuck %.2f s\n", fast->sss.mean,
	       fast->sss_end, fast->sss_max, fast->stuck_s);
	assert_string_equal(slow->name, "wob-100rpm");
	/* developed stick-slip: the bit sticks and reverses, over and over,
	 * the spring winds into its end stop, the severity is above 1 (every
	 * window inside the phase on average, the last one, the largest) and
	 * above the onset's */
	assert_true(fabs(slow->omega2.mean * 60 / (2 * M_PI) - 100) < 5);
	assert_true(fabs(slow->wob.mean - 50) < 5);
	assert_true(slow->stuck_s > 3.0);
	assert_true(slow->reversed_s > 0.5);
	assert_true(slow->windup_max_rad > 0.98 * 2 * M_PI / 3);
	assert_true(slow->stop_contacts > 20);
	assert_true(slow->sss.mean > 1.0);
	assert_true(slow->sss_end > 1.0);
	assert_true(slow->sss_max > 1.0);
	assert_true(onset->sss.mean < slow->sss.mean);
	/* none at 300 RPM: the bit never stops and the oscillation decays */
	assert_true(fabs(fast->omega2.mean * 60 / (2 * M_PI) - 300) < 10);
	assert_true(fast->stuck_s == 0);
	assert_true(fast->sss.mean < 0.5);
	assert_true(fast->sss_end < slow->sss_end / 3);
}

/* config/sim.ini's carriage travel holds one rigsim lifetime of what the
 * README runs on the emulated rig: the demo (mitigation.scn's set points and
 * times), a full live sweep as `rtctl sweep` runs it (sim.ini's own
 * control.sweep_* plateaus, longer than sweep.scn's) and another
 * mitigation run, with no trip and room to spare for the live rig's
 * variation; and the feed-end switch lies beyond the controller's travel
 * limit, as the retract-end one lies behind pos_min_m, so the travel trip
 * comes first and the switch is the backstop. (The offline run has no
 * switches: the emulated rig's are checked against its travel here.) */
static void test_travel_holds_demo_sweep_mitigation(void **state)
{
	(void)state;
	load_sim_ini(NULL, 0);
	const struct ctl_safety_params *sp = &cfg.ctl.safety;
	printf("travel %.3f..%.3f m; switches at %.3f (retract end) and %.3f m (feed end)\n",
	       sp->pos_min_m, sp->pos_max_m, cfg.emu.limit_upper_m, cfg.emu.limit_lower_m);
	assert_true(cfg.emu.limit_upper_m < sp->pos_min_m);
	assert_true(cfg.emu.limit_lower_m > sp->pos_max_m);
	write_scn("0 phase demo\n0 set wob_n=50 top_rpm=100\n0 mode wob\n60 mode feedback\n"
		  "120 mode idle\n"
		  "125 phase sweep\n125 mode sweep\n"
		  "700 phase mitigation\n700 set wob_n=50 top_rpm=100\n700 mode wob\n"
		  "760 mode feedback\n820 mode idle\n825 end\n");
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	assert_non_null(f);
	static struct offline_result r;
	run_every(path, f, 100, &r); /* a row every 0.1 s */
	assert_int_equal(fclose(f), 0);
	unlink(path);
	/* the carriage where each phase ended (t_s, phase, 7 columns, carriage_m) */
	const char *names[3] = { "demo", "sweep", "mitigation" };
	double at_end[3] = { 0, 0, 0 }, most = 0;
	for (char *l = buf; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL) {
		char phase[32];
		double v[8];
		if (sscanf(l, "%*f,%31[^,],%lf,%lf,%lf,%lf,%lf,%lf,%lf", phase, &v[0], &v[1], &v[2],
			   &v[3], &v[4], &v[5], &v[6]) != 8)
			continue; /* the header */
		for (int i = 0; i < 3; i++)
			if (!strcmp(phase, names[i]))
				at_end[i] = v[6];
		if (v[6] > most)
			most = v[6];
	}
	free(buf);
	printf("carriage travel used: demo %.1f mm, sweep %.1f mm (%u plateaus), mitigation "
	       "%.1f mm: %.1f mm of %.1f mm\n",
	       at_end[0] * 1e3, (at_end[1] - at_end[0]) * 1e3, r.plateaus,
	       (at_end[2] - at_end[1]) * 1e3, most * 1e3, sp->pos_max_m * 1e3);
	assert_int_equal(r.trips, 0);
	assert_int_equal(r.refused, 0);
	assert_int_equal(r.plateaus, (uint32_t)(cfg.ctl.control.sweep_wob_steps *
						cfg.ctl.control.sweep_omega_steps));
	assert_true(at_end[0] > 0.005 && at_end[1] - at_end[0] > 0.1 && at_end[2] - at_end[1] > 0.005);
	assert_true(most < sp->pos_max_m - 0.02);
}

static char *run_to_memory(const char *scn_path, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	assert_non_null(f);
	static struct offline_result r;
	run(scn_path, f, &r);
	assert_int_equal(fclose(f), 0);
	return buf;
}

static void test_same_seed_byte_identical_csv(void **state)
{
	(void)state;
	write_scn("0 set wob_n=50 top_rpm=100\n0 mode wob\n3 end\n");
	load_sim_ini(NULL, 0);
	size_t la, lb, lc;
	char *a = run_to_memory(path, &la);
	char *b = run_to_memory(path, &lb);
	const char *ov[] = { "plant.seed=2" };
	load_sim_ini(ov, 1);
	char *c = run_to_memory(path, &lc);
	unlink(path);
	assert_true(la > 3000 * 50); /* 3000 rows */
	assert_int_equal(la, lb);
	assert_memory_equal(a, b, la);
	assert_true(lc != la || memcmp(a, c, la) != 0); /* another seed, other noise */
	/* the header names every column with its unit */
	assert_non_null(strstr(a, "\nt_s,phase,omega1_rad_s,omega2_rad_s,windup_rad,wob_n,tob_nm"));
	size_t rows = 0;
	for (char *p = a; (p = strchr(p, '\n')); p++)
		rows++;
	assert_int_equal(rows, 2 + 3000);
	free(a);
	free(b);
	free(c);
}

static void test_params_and_refusals(void **state)
{
	(void)state;
	load_sim_ini(NULL, 0);
	static struct offline_result r;
	/* feedback only from wob: refused from idle, counted; a live ramp change */
	write_scn("0 mode feedback\n0 param control.wob_ramp_n_s=100\n0 set wob_n=50\n"
		  "0 mode wob\n2 end\n");
	run(path, NULL, &r);
	assert_int_equal(r.refused, 1);
	assert_true(r.phases[0].wob.max > 45); /* 100 N/s: 50 N within 2 s */
	/* a bad live parameter is refused with its scenario line */
	write_scn("0 mode wob\n1 param control.wob_ramp_n_s=-5\n2 end\n");
	struct scn s;
	char err[CFG_ERR_MAX];
	assert_int_equal(scn_load(path, &s, err), 0);
	struct offline_opts o = { .decimate = 1 };
	assert_int_equal(offline_run(&cfg, &s, &o, &r, err), -1);
	scn_free(&s);
	unlink(path);
	char want[160];
	snprintf(want, sizeof want, "%s:2: param: control.wob_ramp_n_s: expected a number", path);
	if (strncmp(err, want, strlen(want)))
		fail_msg("\"%s\" does not start with \"%s\"", err, want);
}

/* Runs rigsim with args; returns its exit status, stderr in err. */
static int rigsim(const char *args, char *err, size_t n)
{
	char cmd[512];
	snprintf(cmd, sizeof cmd, "%s %s 2>&1 >/dev/null", RIGSIM_BIN, args);
	int st;
	char *out = tu_run(cmd, &st);
	snprintf(err, n, "%s", out);
	free(out);
	return st;
}

static void test_program_exit_status_and_messages(void **state)
{
	(void)state;
	char err[1024];
	assert_int_equal(rigsim("--offline -c config/sim.ini --scenario config/scenarios/stickslip.scn "
				"--set control.period_s=0.0015",
				err, sizeof err),
			 2);
	assert_non_null(strstr(err, "not a whole multiple"));
	assert_int_equal(rigsim("--offline -c config/sim.ini --scenario config/scenarios/stickslip.scn "
				"--set rig.j2_kg_m2=x",
				err, sizeof err),
			 2);
	assert_non_null(strstr(err, "rigsim: --set rig.j2_kg_m2: expected a number"));
	assert_int_equal(rigsim("--offline -c config/sim.ini", err, sizeof err), 2);
	assert_non_null(strstr(err, "needs --scenario"));
	assert_int_equal(rigsim("--offline -c /nonexistent.ini --scenario x", err, sizeof err), 2);
	assert_non_null(strstr(err, "/nonexistent.ini: cannot open"));
	assert_int_equal(rigsim("--bogus", err, sizeof err), 2);
	write_scn("0 mode wob\n0.2 end\n");
	char args[256];
	snprintf(args, sizeof args, "--offline -c config/sim.ini --scenario %s --json", path);
	assert_int_equal(rigsim(args, err, sizeof err), 0);
	snprintf(args, sizeof args, "--offline -c config/sim.ini --scenario %s --out /nonexistent/x.csv",
		 path);
	assert_int_equal(rigsim(args, err, sizeof err), 1);
	/* the path, its directory and the fix, as rtctl and rigtune say it */
	if (!strstr(err, "rigsim: /nonexistent/x.csv: cannot create: the directory /nonexistent "
			 "does not exist (--out: create the directory first)"))
		fail_msg("rigsim said: %s", err);
	/* judged before any work: neither output is created when one cannot be */
	char csv[64];
	snprintf(csv, sizeof csv, "/tmp/test_offline.%d.csv", (int)getpid());
	unlink(csv);
	snprintf(args, sizeof args,
		 "--offline -c config/sim.ini --scenario %s --out %s --plateaus /nonexistent/p.csv",
		 path, csv);
	assert_int_equal(rigsim(args, err, sizeof err), 1);
	assert_non_null(strstr(err, "the directory /nonexistent does not exist (--plateaus"));
	assert_int_equal(access(csv, F_OK), -1);
	/* the CSV header names the file and the overrides the run was made of */
	snprintf(args, sizeof args,
		 "--offline -c config/sim.ini --scenario %s --set plant.seed=3 --set "
		 "control.wob_ramp_n_s=20 --out %s",
		 path, csv);
	assert_int_equal(rigsim(args, err, sizeof err), 0);
	FILE *f = fopen(csv, "r");
	assert_non_null(f);
	char head[512] = "";
	assert_non_null(fgets(head, sizeof head, f));
	fclose(f);
	unlink(csv);
	char want[256];
	snprintf(want, sizeof want,
		 "# rigsim --offline: scenario %s, config config/sim.ini --set plant.seed=3 --set "
		 "control.wob_ramp_n_s=20, seed 3; ",
		 path);
	if (strncmp(head, want, strlen(want)))
		fail_msg("header \"%s\", want \"%s...\"", head, want);
	unlink(path);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_scenario_reader),
		cmocka_unit_test(test_stickslip_scenario),
		cmocka_unit_test(test_travel_holds_demo_sweep_mitigation),
		cmocka_unit_test(test_same_seed_byte_identical_csv),
		cmocka_unit_test(test_params_and_refusals),
		cmocka_unit_test(test_program_exit_status_and_messages),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
