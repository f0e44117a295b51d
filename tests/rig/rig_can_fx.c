/*
 * rig_can_fx.c - the fixture of the CAN rig tests (see rig_can_fx.h).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>

#include "tests/rig/rig_can_fx.h"
#include "tests/testutil.h"

#if !defined(RIGSIM_BIN) || !defined(SERVOD_BIN) || !defined(LOADCELLD_BIN) || !defined(STEPPERD_BIN)
#error "tests/rig/rig_tests.mk passes RIGSIM_BIN, SERVOD_BIN, LOADCELLD_BIN and STEPPERD_BIN"
#endif

struct rig_proc rc_procs[RC_NPROC];
bool rc_on[RC_NPROC];
struct bus_reader *rc_tr, *rc_sr, *rc_lr;
struct bus_writer *rc_cw;
uint32_t rc_tare_seq;
static char link_set[256], hub_set[256], sv_if[256], lc_if[256];

/* One cmd record, as rtloop publishes it (feed, top-drive speed, rc_tare_seq). */
void rc_cmd(double feed_m_s, double omega_rad_s)
{
	struct ch_cmd_rec c = { .h.t_ns = bus_now_ns(), .feed_m_s = feed_m_s,
				.omega_cmd_rad_s = omega_rad_s, .tare_seq = rc_tare_seq };
	bus_writer_publish(rc_cw, &c, c.h.t_ns);
}

void rc_fail_with_logs(const char *what)
{
	for (int i = 0; i < RC_NPROC; i++)
		if (rc_on[i])
			rig_dump(&rc_procs[i], 1);
	fail_msg("%s", what);
}

void rc_rig_down(void)
{
	for (int i = RC_NPROC - 1; i >= 0; i--)
		if (rc_on[i]) {
			int rc = rig_stop(&rc_procs[i], 10000);
			rc_on[i] = false;
			if (rc != 0)
				print_message("%s exited %d\n", rc_procs[i].name, rc);
		}
	bus_reader_close(rc_tr);
	bus_reader_close(rc_sr);
	bus_reader_close(rc_lr);
	bus_writer_close(rc_cw);
	rc_tr = rc_sr = rc_lr = NULL;
	rc_cw = NULL;
}

int rc_teardown(void **state)
{
	(void)state;
	rc_rig_down();
	return 0;
}

/* rigsim with the CAN devices and the extra sets, servod, loadcelld, and
 * stepperd when with_stepper. */
void rc_rig_up(const char *const *sim_sets, bool with_stepper)
{
	const char *args[RIG_MAX_ARGS];
	size_t n = 0;
	const char *base[] = { "--set", link_set, "--set", hub_set, "--set", sv_if, "--set", lc_if,
			       "--set", "emulator.servo=can", "--set", "emulator.loadcell=can" };
	for (size_t i = 0; i < sizeof base / sizeof base[0]; i++)
		args[n++] = base[i];
	for (size_t i = 0; sim_sets && sim_sets[i]; i++) {
		args[n++] = "--set";
		args[n++] = sim_sets[i];
	}
	args[n] = NULL;
	rc_cw = rig_cmd_writer();
	rc_tare_seq = 0;
	rig_start(&rc_procs[RC_SIM], "rigsim", RIGSIM_BIN, args);
	rc_on[RC_SIM] = true;
	rc_tr = rig_attach(CH_TRUTH, CH_TYPE_TRUTH, sizeof(struct ch_truth_rec), BUS_FROM_HEAD, 5000);
	const char *drv[] = { "--set", sv_if, "--set", lc_if, NULL };
	rig_start(&rc_procs[RC_SV], "servod", SERVOD_BIN, drv);
	rig_start(&rc_procs[RC_LC], "loadcelld", LOADCELLD_BIN, drv);
	rc_on[RC_SV] = rc_on[RC_LC] = true;
	if (with_stepper) {
		rig_start(&rc_procs[RC_SD], "stepperd", STEPPERD_BIN, NULL);
		rc_on[RC_SD] = true;
	}
	rc_sr = rig_attach(CH_SERVO, CH_TYPE_SERVO, sizeof(struct ch_servo_rec), BUS_FROM_HEAD, 10000);
	rc_lr = rig_attach(CH_LOADCELL, CH_TYPE_LOADCELL, sizeof(struct ch_loadcell_rec), BUS_FROM_HEAD,
			10000);
}

/* Publishes cmd (feed, speed) at 1 kHz for ms (none when silent); *s and *t
 * get the latest servo and truth records; calls seen() rc_on every servo
 * record when given. */
void rc_hold(double feed, double omega, int ms, bool silent, struct ch_servo_rec *s,
		 struct ch_truth_rec *t, void (*seen)(const struct ch_servo_rec *))
{
	int64_t t0 = bus_now_ns();
	struct ch_servo_rec r;
	while (bus_now_ns() - t0 < (int64_t)ms * 1000000) {
		if (!silent)
			rc_cmd(feed, omega);
		while (bus_reader_next(rc_sr, &r, NULL) == 1) {
			*s = r;
			if (seen)
				seen(&r);
		}
		tu_sleep_ms(1);
	}
	if (bus_reader_latest(rc_tr, t) != 1)
		rc_fail_with_logs("no truth record");
}

void rc_setup(const char *tag)
{
	rig_setup(tag);
	static char link_path[200], hub_path[200];
	snprintf(link_path, sizeof link_path, "%s/xbee", rig_dir);
	snprintf(hub_path, sizeof hub_path, "%s/can.sock", rig_dir);
	snprintf(link_set, sizeof link_set, "emulator.xbee_link=%s", link_path);
	snprintf(hub_set, sizeof hub_set, "emulator.can_hub=%s", hub_path);
	snprintf(sv_if, sizeof sv_if, "servod.interface=hub:%s", hub_path);
	snprintf(lc_if, sizeof lc_if, "loadcelld.interface=hub:%s", hub_path);
}
