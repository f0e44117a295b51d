/*
 * test_rig_scenario.c - a scenario played live on the whole emulated rig
 * (rigsim with the CiA 402 drive and the load cell on its CAN hub, xbeed,
 * stepperd, servod, loadcelld, rtloop), its events
 * sent to rtloop's control socket at their times (scn_request), against the
 * offline run of the same scenario (`rigsim --offline`): the stick-slip
 * severity rtloop saw (its ctl records' omega2, through the sensor's frames
 * and xbeed) matches the offline run's within 10%, with the same statistic
 * (offline_stats.h: the mean of the sliding-window SSS over the phase),
 * phase by phase.
 *
 * The scenario is config/scenarios/stickslip.scn itself, cut at 35 s (a
 * copy of the file's lines before 35 s, then "35 end"; the issue asks for
 * at least 30 s live): its `onset` phase (0-10 s: WOB control at 50 N and
 * 100 RPM from rest, the bit reaching the rock and the oscillation
 * growing) and the first 25 s of `wob-100rpm`, the developed stick-slip
 * cycle (its windows 15-35 s). Each phase is held to 10% of the offline
 * run's, the developed one required (the onset's SSS is over its windows
 * 5-10 s).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "rtloop/ctl_sss.h"
#include "shm/channels.h"
#include "tests/rig/rig_harness.h"
#include "tests/testutil.h"
#include "tools/rigsim/offline.h"
#include "tools/rigsim/offline_stats.h"
#include "tools/rigsim/scenario.h"

#define SCENARIO "config/scenarios/stickslip.scn"
#define CUT_S 35
#define COMPARED "wob-100rpm" /* the developed cycle: must be there, with its SSS */
#define MAX_PHASES 8

enum { SIM, XB, SD, SV, LC, RTL, NPROC };
static struct rig_proc procs[NPROC];
static bool on[NPROC];

static void fail_with_logs(const char *what)
{
	for (int i = 0; i < NPROC; i++)
		if (on[i])
			rig_dump(&procs[i], 1);
	fail_msg("%s", what);
}

/* The offline run's SSS of the named phase (NAN when it has none: a
 * phase shorter than the window). */
static double offline_sss(const char *scn, const char *phase)
{
	char cmd[512];
	snprintf(cmd, sizeof cmd, "%s --offline -c config/sim.ini --scenario %s --json", RIGSIM_BIN,
		 scn);
	int st;
	char *out = tu_run(cmd, &st);
	assert_int_equal(st, 0);
	char key[OFFLINE_PHASE_NAME + 16];
	snprintf(key, sizeof key, "{\"name\": \"%.*s\",", OFFLINE_PHASE_NAME, phase);
	const char *p = strstr(out, key);
	if (!p)
		print_message("offline run: %s", out);
	assert_non_null(p);
	const char *k = strstr(p, "\"sss\": ");
	assert_non_null(k);
	double v = strncmp(k + 7, "null", 4) ? strtod(k + 7, NULL) : NAN;
	free(out);
	return v;
}

/* Copies the scenario file's lines before cut_s (comments and blank lines
 * too) to dst and ends it there ("<cut_s> end"). */
static void cut_scenario(const char *src, const char *dst, int cut_s)
{
	FILE *in = fopen(src, "r"), *out = fopen(dst, "w");
	assert_non_null(in);
	assert_non_null(out);
	char line[512];
	while (fgets(line, sizeof line, in)) {
		const char *p = line + strspn(line, " \t");
		char *end;
		double t = strtod(p, &end);
		if (*p == '#' || *p == '\n' || *p == 0 || end == p || t < cut_s)
			fputs(line, out);
	}
	fprintf(out, "%d end\n", cut_s);
	fclose(in);
	assert_int_equal(fclose(out), 0);
}

/* Begins the phases of scn that have started by t_ns (scenario time) in
 * p[*n..], as the offline run switches them at their events' times. */
static void phase_at(const struct scn *scn, struct offline_phase *p, size_t *n, int64_t t_ns)
{
	for (size_t e = 0, seen = 0; e < scn->n && scn->ev[e].t_ns <= t_ns; e++) {
		if (scn->ev[e].kind != SCN_PHASE)
			continue;
		if (seen++ == *n && *n < MAX_PHASES) {
			offline_phase_begin(&p[*n], scn->ev[e].text, (double)scn->ev[e].t_ns * 1e-9);
			(*n)++;
		}
	}
}

static void test_stickslip_live_matches_offline(void **state)
{
	(void)state;
	static struct offline_config cfg;
	char err[CFG_ERR_MAX];
	assert_int_equal(offline_config_load(&cfg, "config/sim.ini", NULL, 0, err), 0);
	char scn_path[200];
	snprintf(scn_path, sizeof scn_path, "%s/stickslip-%ds.scn", rig_dir, CUT_S);
	cut_scenario(SCENARIO, scn_path, CUT_S);
	static struct scn scn, full;
	char serr[SCN_ERR_MAX];
	if (scn_load(scn_path, &scn, serr) < 0 || scn_load(SCENARIO, &full, serr) < 0)
		fail_msg("%s", serr);
	/* the copy is the file's events before the cut, then its end */
	size_t nfull = 0;
	while (nfull < full.n && full.ev[nfull].t_ns < (int64_t)CUT_S * 1000000000)
		nfull++;
	assert_int_equal(scn.n, nfull + 1);
	for (size_t i = 0; i < nfull; i++) {
		assert_int_equal(scn.ev[i].kind, full.ev[i].kind);
		assert_true(scn.ev[i].t_ns == full.ev[i].t_ns && scn.ev[i].value == full.ev[i].value);
		assert_string_equal(scn.ev[i].text, full.ev[i].text);
	}
	assert_int_equal(scn.ev[nfull].kind, SCN_END);
	assert_true(scn.end_ns == (int64_t)CUT_S * 1000000000);
	assert_true(full.end_ns > scn.end_ns);
	scn_free(&full);

	/* (rig_start gives every process the instance, the XBee link, the CAN
	 * hub and rtloop's socket path in rig_dir) */
	const char *sock = rig_paths.socket;
	/* staleness windows of 0.1 s (not the 13 ms defaults): on this shared
	 * 2-core VM even SCHED_FIFO threads have been seen to wake 10 ms late,
	 * and the I/O daemons are SCHED_OTHER; the subject here is the rig's
	 * behaviour, not the host's worst hiccup (trips on stale channels are
	 * tests/rtloopd's and the drivers' own tests) */
	const char *rt[] = { "--set", "rtloop.xbee_stale_s=0.1", "--set",
			     "rtloop.servo_stale_s=0.1", "--set", "rtloop.loadcell_stale_s=0.1",
			     "--set", "rtloop.stepper_stale_s=0.1",
			     /* nor its stalls (tests/rig/test_rig_faults' subject) */
			     "--set", "safety.stall_trip_s=0", NULL };
	rig_start(&procs[SIM], "rigsim", RIGSIM_BIN, NULL);
	on[SIM] = true;
	struct bus_reader *tr = rig_attach(CH_TRUTH, CH_TYPE_TRUTH, sizeof(struct ch_truth_rec),
					   BUS_FROM_HEAD, 5000);
	rig_start(&procs[XB], "xbeed", XBEED_BIN, NULL);
	rig_start(&procs[SD], "stepperd", STEPPERD_BIN, NULL);
	rig_start(&procs[SV], "servod", SERVOD_BIN, NULL);
	const char *lc[] = { "--set", "loadcelld.stale_s=0.1", NULL };
	rig_start(&procs[LC], "loadcelld", LOADCELLD_BIN, lc);
	on[XB] = on[SD] = on[SV] = on[LC] = true;
	rig_start(&procs[RTL], "rtloop", RTLOOP_BIN, rt);
	on[RTL] = true;
	struct bus_reader *cr = rig_attach(CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec),
					   BUS_FROM_OLDEST, 20000);
	char reply[2048];
	int ok = -1;
	for (int i = 0; i < 1000 && ok < 0; i++)
		if ((ok = rig_request(sock, "status", reply, sizeof reply)) < 0)
			tu_sleep_ms(10);
	if (ok < 0)
		fail_with_logs("rtloop's control socket never answered");
	if (rig_wait_ready(15000) < 0)
		fail_with_logs("the rig did not come up");

	/* the live phase, accumulated as the offline simulator does */
	size_t cap = ctl_sss_capacity(cfg.ctl.safety.sss_window_s, cfg.ctl.control.period_s);
	void *mem = calloc(1, ctl_sss_bytes(cap));
	void *mem_t = calloc(1, ctl_sss_bytes(cap));
	struct ctl_sss w, wt;
	ctl_sss_init(&w, cap, mem, cfg.ctl.safety.sss_window_s);
	ctl_sss_init(&wt, cap, mem_t, cfg.ctl.safety.sss_window_s);
	/* the scenario's phases as the offline run keeps them: one SSS window
	 * across them, a phase from its event's time (the events before the
	 * first phase are none here: it starts at 0) */
	static struct offline_phase ph[MAX_PHASES], pt[MAX_PHASES];
	size_t nph = 0, nph_t = 0;
	struct ch_ctl_rec c;
	while (bus_reader_next(cr, &c, NULL) == 1)
		; /* the rig idling before the scenario starts */
	int64_t t0 = bus_now_ns();
	size_t next = 0;
	uint64_t nctl = 0, lost_total = 0;
	while (bus_now_ns() - t0 < scn.end_ns) {
		int64_t t = bus_now_ns() - t0;
		for (; next < scn.n && scn.ev[next].t_ns <= t; next++) {
			char line[256];
			if (scn_request(&scn.ev[next], line, sizeof line) != 1)
				continue;
			if (rig_request(sock, line, reply, sizeof reply) < 0 || strncmp(reply, "ok", 2))
				fail_with_logs(reply);
		}
		uint64_t lost;
		while (bus_reader_next(cr, &c, &lost) == 1) {
			lost_total += lost;
			nctl++;
			struct offline_sample s = { .t_ns = c.h.t_ns - t0, .omega2_rad_s = c.omega2_rad_s,
						    .wob_n = c.wob_n, .tob_nm = c.tob_nm,
						    .windup_rad = c.windup_rad };
			if (s.t_ns < 0)
				continue; /* published before the scenario started */
			phase_at(&scn, ph, &nph, s.t_ns);
			if (nph)
				offline_phase_add(&ph[nph - 1], &w, &s, cfg.ctl.control.period_s);
			if (c.trips)
				fail_with_logs("rtloop tripped during the scenario");
		}
		struct ch_truth_rec tt;
		while (bus_reader_next(tr, &tt, NULL) == 1) {
			struct offline_sample s = { .t_ns = tt.h.t_ns - t0, .omega2_rad_s = tt.omega2_rad_s,
						    .wob_n = tt.wob_n, .tob_nm = tt.tob_nm,
						    .windup_rad = tt.windup_rad };
			if (s.t_ns < 0)
				continue; /* the rig idling before the scenario starts */
			phase_at(&scn, pt, &nph_t, s.t_ns);
			if (nph_t)
				offline_phase_add(&pt[nph_t - 1], &wt, &s, cfg.plant.sim.step_s);
		}
		tu_sleep_ms(5);
	}
	double live_s = (double)(bus_now_ns() - t0) * 1e-9;
	print_message("live %.1f s of %s cut at %d s: %llu ctl records (%llu lost to the ring)\n",
		      live_s, SCENARIO, CUT_S, (unsigned long long)nctl,
		      (unsigned long long)lost_total);
	const struct offline_phase *cmp = NULL;
	double want[MAX_PHASES];
	bool far = false;
	for (size_t i = 0; i < nph; i++) {
		const struct offline_phase *p = &ph[i], *q = i < nph_t ? &pt[i] : NULL;
		double off = want[i] = offline_sss(scn_path, p->name);
		print_message("  %-11s %5.1f-%5.1f s: rtloop's SSS %.3f (true bit speed %.3f), "
			      "offline %.3f: %+.1f%%; bit speed %.1f RPM, WOB %.1f N, stuck %.1f s\n",
			      p->name, p->t_begin_s, p->t_end_s, p->sss_valid ? p->sss.mean : NAN,
			      q && q->sss_valid ? q->sss.mean : NAN, off,
			      100 * (p->sss.mean - off) / off, p->omega2.mean * 60 / (2 * M_PI),
			      p->wob.mean, p->stuck_s);
		if (!strcmp(p->name, COMPARED))
			cmp = p;
		/* every phase the offline run has an SSS for, within 10% */
		if (isfinite(off) && (!p->sss_valid || fabs(p->sss.mean - off) > 0.10 * off))
			far = true;
	}
	assert_true(live_s >= 30);
	assert_true(nctl > 30000);
	/* the developed phase accumulated up to the cut, with its SSS */
	assert_non_null(cmp);
	assert_true(cmp->sss_valid && cmp->t_end_s > CUT_S - 0.1);
	assert_true(isfinite(want[cmp - ph]));
	if (far)
		fail_with_logs("the live stick-slip severity is not within 10% of the offline run's");
	for (int i = NPROC - 1; i >= 0; i--)
		if (on[i] && rig_stop(&procs[i], 15000) != 0)
			fail_with_logs("a process did not exit 0 on SIGTERM");
	bus_reader_close(tr);
	bus_reader_close(cr);
	free(mem);
	free(mem_t);
	scn_free(&scn);
}

int main(void)
{
	tu_filter_from_env();
	rig_setup("rigscn");
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_stickslip_live_matches_offline),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
