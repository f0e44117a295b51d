/*
 * test_rig_rtctl.c - rtctl, the operator's tool, against the full emulated
 * rig: rigsim with the CiA 402 drive and the load cell on its CAN hub
 * (emulator.servo = can, loadcell = can, as config/sim.ini has them),
 * xbeed, stepperd, servod, loadcelld and rtloop, rtctl run as a program the
 * way an operator runs it (tests/rtctl runs it with the top drive and the
 * load cell played directly on the bus, without servod and loadcelld).
 *
 * What it proves, the cases in order on one rig:
 *   - drilling (`rtctl mode wob`), `rtctl status --json` parses (python's
 *     json module), says every channel alive, and its omega1 and WOB are
 *     values servod and loadcelld published on the bus while rtctl ran
 *     (to its 9 printed digits);
 *   - `rtctl tare` is refused with the bit on the rock (loaded beyond
 *     safety.tare_max_n) in idle, and after `rtctl mode open-loop
 *     feed_mm_s=-1` has retracted the bit and `rtctl mode idle` stopped the
 *     rig, succeeds: rtloop's cmd.tare_seq reaches loadcelld, which tares
 *     (its records flag the tare running, then tared, never rejected), and
 *     the WOB rtctl then shows is the truth's (0 off the rock) within the
 *     sensor's noise ([sensors] wob_sigma_n, wob_lsb_n).
 *
 * Timing bounds are generous: the machine is a shared 2-core VM.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "shm/channels.h"
#include "tests/rig/rig_harness.h"
#include "tests/rtctl/rtctl_testlib.h"
#include "tests/testutil.h"
#include "tools/rigsim/offline.h"

enum { SIM, XB, SD, SV, LC, RTL, NPROC };
static struct rig_proc procs[NPROC];
static char rtctl[600];
static struct bus_reader *tr, *sr, *lr, *cr;
static struct offline_config cfg;

static void fail_with_logs(const char *what)
{
	rig_dump(procs, NPROC);
	fail_msg("%s", what);
}

static int rig_up(void **state)
{
	(void)state;
	char err[CFG_ERR_MAX];
	assert_int_equal(offline_config_load(&cfg, "config/sim.ini", NULL, 0, err), 0);
	/* the file has both devices on the CAN bus: servod and loadcelld drive them */
	assert_int_equal(cfg.emu.servo, EMU_CAN);
	assert_int_equal(cfg.emu.loadcell, EMU_CAN);
	snprintf(rtctl, sizeof rtctl, "%s -c config/sim.ini --instance %s --socket %s", RTCTL_BIN,
		 rig_inst, rig_paths.socket);
	/* staleness windows of 0.1 s (not the files' 13 ms): this shared VM's
	 * hiccups are not rtctl's subject (tests/rig/test_rig_scenario.c) */
	const char *rt[] = { "--set", "rtloop.xbee_stale_s=0.1", "--set", "rtloop.servo_stale_s=0.1",
			     "--set", "rtloop.loadcell_stale_s=0.1", "--set",
			     "rtloop.stepper_stale_s=0.1", "--set", "safety.stall_trip_s=0", NULL };
	rig_start(&procs[SIM], "rigsim", RIGSIM_BIN, NULL);
	tr = rig_attach(CH_TRUTH, CH_TYPE_TRUTH, sizeof(struct ch_truth_rec), BUS_FROM_HEAD, 5000);
	rig_start(&procs[XB], "xbeed", XBEED_BIN, NULL);
	rig_start(&procs[SD], "stepperd", STEPPERD_BIN, NULL);
	rig_start(&procs[SV], "servod", SERVOD_BIN, NULL);
	const char *lc[] = { "--set", "loadcelld.stale_s=0.1", NULL };
	rig_start(&procs[LC], "loadcelld", LOADCELLD_BIN, lc);
	rig_start(&procs[RTL], "rtloop", RTLOOP_BIN, rt);
	cr = rig_attach(CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec), BUS_FROM_HEAD, 20000);
	sr = rig_attach(CH_SERVO, CH_TYPE_SERVO, sizeof(struct ch_servo_rec), BUS_FROM_HEAD, 10000);
	lr = rig_attach(CH_LOADCELL, CH_TYPE_LOADCELL, sizeof(struct ch_loadcell_rec),
			BUS_FROM_HEAD, 10000);
	char reply[2048];
	int ok = -1;
	for (int i = 0; i < 1000 && ok < 0; i++)
		if ((ok = rig_request(rig_paths.socket, "status", reply, sizeof reply)) < 0)
			tu_sleep_ms(10);
	if (ok < 0)
		fail_with_logs("rtloop's control socket never answered");
	if (rig_wait_ready(15000) < 0)
		fail_with_logs("the rig did not come up");
	return 0;
}

static int rig_down(void **state)
{
	(void)state;
	for (int i = NPROC - 1; i >= 0; i--)
		if (procs[i].pid) {
			int rc = rig_stop(&procs[i], 15000);
			if (rc != 0)
				print_message("%s exited %d\n", procs[i].name, rc);
		}
	bus_reader_close(tr);
	bus_reader_close(sr);
	bus_reader_close(lr);
	bus_reader_close(cr);
	return 0;
}

/* `rtctl <args>`: exit status want, output containing needle. */
static void expect(int want, const char *needle, const char *args)
{
	int st;
	char *out = rtt_run(rtctl, &st, "%s", args);
	bool good = st == want && strstr(out, needle);
	free(out);
	if (!good) {
		print_message("expected exit %d and \"%s\" from rtctl %s\n", want, needle, args);
		fail_with_logs("unexpected rtctl output");
	}
}

/* The latest ctl record after waiting up to ms for one where done() holds
 * (false if it never did). */
static bool ctl_until(int ms, bool (*done)(const struct ch_ctl_rec *), struct ch_ctl_rec *c)
{
	for (int t = 0; t <= ms; t += 20) {
		if (bus_reader_latest(cr, c) == 1 && done(c))
			return true;
		tu_sleep_ms(20);
	}
	return false;
}

static bool at_rest(const struct ch_ctl_rec *c)
{
	return c->mode == CTL_MODE_IDLE && c->feed_m_s == 0 && c->omega_cmd_rad_s == 0;
}

static bool unloaded(const struct ch_ctl_rec *c)
{
	return fabs(c->wob_n) < 0.5;
}

#define PY_FIELDS                                                                            \
	"python3 -c 'import json,sys; d=json.load(sys.stdin); c=d[\"channels\"]; "           \
	"print(\"%%.17g %%.17g %%d %%d %%s\" %% (d[\"omega1_rad_s\"], d[\"wob_n\"], "         \
	"d[\"all_alive\"], len(c), d[\"rtloop\"][\"mode\"]))'"

/* `rtctl status --json`, parsed by python: omega1, WOB, every channel
 * alive, the channel count, rtloop's mode. 0, or -1 when it did not parse. */
static int status_json(double *omega1, double *wob, int *alive, int *nchan, char mode[32])
{
	char cmd[1200];
	snprintf(cmd, sizeof cmd, "%s status --json | " PY_FIELDS, rtctl);
	int st;
	char *out = tu_run(cmd, &st);
	print_message("rtctl status --json, as python read it: %s", out);
	int n = sscanf(out, "%lf %lf %d %d %31s", omega1, wob, alive, nchan, mode);
	free(out);
	return st == 0 && n == 5 ? 0 : -1;
}

static struct ch_servo_rec S[8192];
static struct ch_loadcell_rec L[8192];

/* Whether v is, to 9 significant digits, one of the values seen. */
static bool one_of(double v, const double *seen, size_t n, double *nearest)
{
	*nearest = NAN;
	for (size_t i = 0; i < n; i++)
		if (isnan(*nearest) || fabs(seen[i] - v) < fabs(*nearest - v))
			*nearest = seen[i];
	return n && fabs(*nearest - v) <= 1e-8 * fabs(v) + 1e-12;
}

static void test_status_json_agrees_with_the_bus_while_drilling(void **state)
{
	(void)state;
	expect(0, "ok mode wob", "mode wob top_rpm=100 wob_n=30");
	struct ch_ctl_rec c;
	tu_sleep_ms(6000); /* onto the rock, the WOB loop settling */
	int alive = 0, nchan = 0, ok = -1;
	double w1 = NAN, wob = NAN;
	char mode[32] = "";
	size_t ns = 0, nl = 0;
	uint64_t lost_s = 0, lost_l = 0;
	/* a heartbeat can be late for a moment on a loaded machine: 3 tries */
	for (int i = 0; i < 3 && !(ok == 0 && alive); i++) {
		struct ch_servo_rec s;
		struct ch_loadcell_rec l;
		while (bus_reader_next(sr, &s, NULL) == 1)
			;
		while (bus_reader_next(lr, &l, NULL) == 1)
			;
		ok = status_json(&w1, &wob, &alive, &nchan, mode);
		/* what servod and loadcelld published while rtctl ran */
		uint64_t lost;
		ns = nl = 0;
		lost_s = lost_l = 0;
		while (ns < 8192 && bus_reader_next(sr, &S[ns], &lost) == 1) {
			lost_s += lost;
			ns++;
		}
		while (nl < 8192 && bus_reader_next(lr, &L[nl], &lost) == 1) {
			lost_l += lost;
			nl++;
		}
	}
	if (ok < 0)
		fail_with_logs("rtctl status --json did not parse");
	if (!alive || nchan != 7)
		fail_with_logs("rtctl status --json: not every one of the 7 channels alive");
	assert_string_equal(mode, "wob");
	static double vs[8192], vl[8192];
	for (size_t i = 0; i < ns; i++)
		vs[i] = S[i].omega1_rad_s;
	for (size_t i = 0; i < nl; i++)
		vl[i] = L[i].wob_n;
	double near_s, near_l;
	bool in_s = one_of(w1, vs, ns, &near_s), in_l = one_of(wob, vl, nl, &near_l);
	struct ch_truth_rec t;
	assert_int_equal(bus_reader_latest(tr, &t), 1);
	print_message("rtctl: omega1 %.9g rad/s (servo channel's nearest record of %zu while it "
		      "ran: %.9g; %llu lost), WOB %.9g N (loadcell channel's nearest of %zu: %.9g; "
		      "%llu lost); truth now %.3f rad/s, %.2f N\n",
		      w1, ns, near_s, (unsigned long long)lost_s, wob, nl, near_l,
		      (unsigned long long)lost_l, t.omega1_rad_s, t.wob_n);
	if (!in_s || !in_l)
		fail_with_logs("rtctl's omega1 or WOB is none of the values on the bus while it ran");
	/* drilling: the values are the top drive's and the bit's on the rock */
	assert_true(fabs(w1 - 100 * 2 * M_PI / 60) < 0.5);
	assert_true(wob > 10);
	assert_int_equal(bus_reader_latest(cr, &c), 1);
	assert_int_equal(c.trips, 0);
}

static void test_tare_through_loadcelld(void **state)
{
	(void)state;
	struct ch_ctl_rec c;
	expect(0, "ok mode idle", "mode idle");
	if (!ctl_until(10000, at_rest, &c))
		fail_with_logs("the rig did not come to rest in idle");
	print_message("idle, at rest, on the rock: rtloop's WOB %.2f N\n", c.wob_n);
	assert_true(fabs(c.wob_n) > cfg.ctl.safety.tare_max_n);
	expect(1, "the bit may be on the rock", "tare");

	/* retract off the rock, then idle at rest */
	expect(0, "ok mode open-loop", "mode open-loop top_rpm=0 feed_mm_s=-1");
	if (!ctl_until(5000, unloaded, &c))
		fail_with_logs("the retract did not unload the bit");
	tu_sleep_ms(300); /* 0.3 mm clear of the rock */
	expect(0, "ok mode idle", "mode idle");
	if (!ctl_until(10000, at_rest, &c))
		fail_with_logs("the rig did not come to rest in idle");
	struct ch_truth_rec t;
	assert_int_equal(bus_reader_latest(tr, &t), 1);
	print_message("retracted: truth WOB %.3f N, carriage %.4f mm, rock face %.4f mm\n", t.wob_n,
		      t.carriage_m * 1e3, (cfg.plant.axial.rock_face_m + t.depth_m) * 1e3);
	assert_true(t.wob_n == 0);

	struct ch_loadcell_rec l;
	while (bus_reader_next(lr, &l, NULL) == 1)
		;
	expect(0, "ok tare: tare requested", "tare");
	bool began = false, done = false, rejected = false;
	int ms = 0;
	for (; ms < 5000 && !done; ms += 5) {
		while (bus_reader_next(lr, &l, NULL) == 1) {
			if (l.flags & CH_LOADCELL_TARING)
				began = true;
			else if (began && !done) {
				done = true;
				rejected = l.flags & CH_LOADCELL_TARE_REJECTED;
			}
		}
		tu_sleep_ms(5);
	}
	print_message("loadcelld: tare %s after about %d ms (flags 0x%x)\n",
		      !began ? "never began" : !done ? "never ended" : rejected ? "rejected" : "done",
		      ms, l.flags);
	if (!done || rejected || !(l.flags & CH_LOADCELL_TARED))
		fail_with_logs("rtctl tare did not make loadcelld tare");
	if (!tu_file_has(procs[LC].log, "loadcelld", "tare done", 2000))
		fail_with_logs("loadcelld did not report the tare done");
	char *log = rig_log(&procs[LC]);
	bool by_cmd = strstr(log, "requested by cmd tare_seq 1");
	free(log);
	if (!by_cmd)
		fail_with_logs("loadcelld's log does not say the tare came by cmd.tare_seq 1");

	/* the zero rtctl now shows: the truth's, off the rock, within noise */
	const struct plant_sensors *ps = &cfg.plant.sensors;
	double sigma = ps->noise ? ps->wob_sigma_n : 0;
	double bound = 6 * sigma + 4 * sigma / sqrt(cfg.loadcelld.tare_samples) + ps->wob_lsb_n +
		       cfg.loadcelld.force_lsb_n;
	int alive, nchan;
	double w1, wob;
	char mode[32];
	if (status_json(&w1, &wob, &alive, &nchan, mode) < 0)
		fail_with_logs("rtctl status --json did not parse");
	assert_int_equal(bus_reader_latest(tr, &t), 1);
	print_message("after the tare: rtctl's WOB %.4f N, truth %.4f N (bound %.3f N)\n", wob,
		      t.wob_n, bound);
	assert_string_equal(mode, "idle");
	assert_true(fabs(wob - t.wob_n) <= bound);
}

int main(void)
{
	tu_filter_from_env();
	rig_setup("rigrtctl");
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_status_json_agrees_with_the_bus_while_drilling),
		cmocka_unit_test(test_tare_through_loadcelld),
	};
	return cmocka_run_group_tests(tests, rig_up, rig_down);
}
