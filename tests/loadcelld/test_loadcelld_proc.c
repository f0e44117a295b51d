/*
 * test_loadcelld_proc.c - the loadcelld daemon as a child process on a CAN
 * hub the test runs (in a thread, as rigsim runs it), with the test playing
 * the load cell: a thread sends its TPDO (force mN, torque uN*m, int32 LE)
 * at 1 kHz with known values plus seeded uniform noise. loadcelld runs on
 * config/sim.ini with a private bus instance and interface = hub:PATH; the
 * test reads its `loadcell` channel:
 *  - tare at start: exactly the 500 frames flagged TARING (the last one
 *    completing it) give the offset (to 1e-9 N), every later record is
 *    raw * LSB - offset (to 1e-9), WOB/TOB equal the load put on within the
 *    noise, one record per frame (sample_counter +1, none lost), receive
 *    times ordered, READY=1 only after the first frame;
 *  - a tare request by cmd tare_seq (after its baseline; a restarted
 *    rtloop's first value is a new baseline) and by SIGUSR1 re-tares to
 *    the new offset; a noisy tare is rejected and the old
 *    offset kept; over range flagged from the first frame beyond the limit,
 *    logged once per episode, cleared after;
 *  - frames stop: one STALE record within stale_s + margin, heartbeat
 *    alive; the sensor frozen (its last frame repeated): flagged STALE
 *    within stale_s + margin of the first repeat, logged once; both clear
 *    when live frames come back;
 *  - garbage (other identifiers, 29-bit, RTR, too short) and error frames
 *    (bus-off, error-passive): no record from them, no stall; what the
 *    receive filter refuses is not counted (the hub's port drops it as the
 *    kernel does on SocketCAN: "other identifiers 0"), the rest is counted
 *    exactly in the exit summary;
 *  - the hub gone: reported, STALE, reconnected with back-off when it is
 *    back, no exit;
 *  - memory that cannot be locked: a warning, or exit 2 with
 *    loadcelld.refuse_degraded before the channel exists;
 *  - SIGTERM and SIGINT: exit 0; a bad configuration: exit 2 with
 *    "loadcelld: FILE:LINE: key: problem"; a SocketCAN interface on a
 *    kernel without CAN: exit 1 with the fix.
 * Timing is only bounded generously (a shared 2-core machine). Every test
 * removes its files, its child, its hub socket and its segments.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "drivers/can/can_error.h"
#include "drivers/can/can_port.h"
#include "tests/loadcelld/lcd_fixture.h"

#ifndef LOADCELLD_BIN
#error "LOADCELLD_BIN must name the loadcelld binary"
#endif

/* ---- tests ---- */

static void test_tare_at_start_and_values(void **state)
{
	(void)state;
	lcd_notes_start();
	lcd_start(NULL);
	/* no frame yet: STATUS lines but no READY=1 for 300 ms */
	tu_sleep_ms(300);
	assert_true(atomic_load(&nt.status) > 0);
	assert_int_equal(atomic_load(&nt.ready), 0);

	/* 20 N and 0.3 N*m of offset, +-20 counts of noise */
	int64_t t_sensor = bus_now_ns();
	lcd_sensor_start(20000, 300000, 20, 20);
	for (int t = 0; t < WAIT_MS && !atomic_load(&nt.ready); t += 5)
		tu_sleep_ms(5);
	assert_int_equal(atomic_load(&nt.ready), 1);
	assert_true(atomic_load(&nt.ready_ns) > t_sensor);
	assert_true(lcd_log_has("first frame from COB-ID 0x182", 100));

	double off_n, off_nm;
	lcd_tare_at_start(&off_n, &off_nm);
	/* the mean of 500 samples of +-20 counts: within 4 sigma of the truth */
	assert_true(fabs(off_n - 20.0) < 4 * 0.0118 / sqrt(TARE_N));
	assert_true(fabs(off_nm - 0.3) < 4 * 11.8e-6 / sqrt(TARE_N));

	/* 50 N and 0.1 N*m on the bit: every record is raw * LSB - offset, to
	 * 1e-9, i.e. exactly what was sent, tared */
	atomic_store(&sn.force_mn, 70000);
	atomic_store(&sn.torque_unm, 400000);
	struct ch_loadcell_rec rec;
	lcd_wait_raw(&rec, 70000, 20);
	uint32_t counter = rec.sample_counter;
	int64_t t_prev = rec.h.t_ns;
	double max_dev_n = 0, max_dev_nm = 0;
	for (int i = 0; i < 1000; i++) {
		lcd_need_rec(&rec);
		if (rec.sample_counter == counter)
			continue; /* a silence record from a scheduling hiccup */
		assert_int_equal(rec.sample_counter, counter + 1);
		counter = rec.sample_counter;
		assert_true(rec.h.t_ns >= t_prev && rec.h.t_ns <= bus_now_ns());
		t_prev = rec.h.t_ns;
		assert_int_equal(rec.flags, CH_LOADCELL_TARED);
		assert_true(fabs(rec.wob_n - (rec.raw_force * 1e-3 - off_n)) < 1e-9);
		assert_true(fabs(rec.tob_nm - (rec.raw_torque * 1e-6 - off_nm)) < 1e-12);
		assert_true(abs(rec.raw_force - 70000) <= 20 && abs(rec.raw_torque - 400000) <= 20);
		max_dev_n = fmax(max_dev_n, fabs(rec.wob_n - 50.0));
		max_dev_nm = fmax(max_dev_nm, fabs(rec.tob_nm - 0.1));
	}
	/* within the noise (20 LSB) and the tare's error */
	assert_true(max_dev_n <= 0.020 + fabs(off_n - 20.0) + 1e-9);
	assert_true(max_dev_nm <= 20e-6 + fabs(off_nm - 0.3) + 1e-12);
	assert_int_equal(fx.lost, 0);
	/* the watchdog (200 ms) is fed while the loop turns */
	int wd0 = atomic_load(&nt.watchdogs);
	tu_sleep_ms(500);
	int watchdogs = atomic_load(&nt.watchdogs) - wd0;
	assert_true(watchdogs >= 2);
	printf("tare at start: offset %.6f N (sent 20 N +- 0.020), %.9f N*m; under load max "
	       "|WOB - 50 N| %.4f N, |TOB - 0.1| %.6f N*m; watchdog kicks in 0.5 s: %d\n",
	       off_n, off_nm, max_dev_n, max_dev_nm, watchdogs);

	/* every frame sent became a record: stop sending, then compare */
	atomic_store(&sn.run, 0);
	tu_sleep_ms(200);
	unsigned long long sent = atomic_load(&sn.sent);
	while (lcd_next_rec(&rec, 200)) {
	}
	assert_int_equal(rec.sample_counter, (uint32_t)sent);
	assert_true(rec.flags & CH_LOADCELL_STALE); /* and the silence said so */
	const char *sum = lcd_stop(SIGTERM);
	for (int t = 0; t < WAIT_MS && !atomic_load(&nt.stopping); t += 5)
		tu_sleep_ms(5);
	assert_int_equal(atomic_load(&nt.stopping), 1);
	char want[64];
	snprintf(want, sizeof want, "frames %llu, garbage 0", sent);
	if (!strstr(sum, want))
		fail_msg("summary lacks \"%s\": %s", want, sum);
}

static void publish_cmd(uint32_t tare_seq)
{
	struct ch_cmd_rec c = { .h.t_ns = bus_now_ns(), .tare_seq = tare_seq };
	bus_writer_publish(fx.cmd, &c, bus_now_ns());
}

static void test_tare_requests_and_rejection(void **state)
{
	(void)state;
	fx.cmd = bus_writer_open(fx.inst, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec), NULL);
	assert_non_null(fx.cmd);
	publish_cmd(5);
	lcd_sensor_start(20000, 300000, 20, 20);
	lcd_start(NULL);
	double off_n, off_nm;
	lcd_tare_at_start(&off_n, &off_nm);
	assert_true(lcd_log_has("tare_seq 5 taken as the baseline", WAIT_MS));
	assert_true(lcd_log_has("tare done", WAIT_MS));

	/* the cell's zero drifts to 30 N: WOB reads 10 N until a tare */
	atomic_store(&sn.force_mn, 30000);
	atomic_store(&sn.torque_unm, 350000);
	struct ch_loadcell_rec rec;
	lcd_wait_raw(&rec, 30000, 20);
	assert_true(fabs(rec.wob_n - 10.0) < 0.03);
	publish_cmd(5); /* the same value: no request */
	publish_cmd(6);
	lcd_wait_flags(&rec, CH_LOADCELL_TARING, 0);
	lcd_wait_flags(&rec, CH_LOADCELL_TARED, CH_LOADCELL_TARING);
	double off2 = rec.raw_force * 1e-3 - rec.wob_n;
	assert_true(fabs(off2 - 30.0) < 0.005);
	assert_true(fabs(rec.raw_torque * 1e-6 - rec.tob_nm - 0.35) < 1e-5);
	assert_true(lcd_log_has("requested by cmd tare_seq 6", 100));
	assert_int_equal(lcd_log_count("requested by cmd"), 1);

	/* SIGUSR1 tares too */
	atomic_store(&sn.force_mn, 25000);
	lcd_wait_raw(&rec, 25000, 20);
	assert_int_equal(kill(fx.pid, SIGUSR1), 0);
	lcd_wait_flags(&rec, CH_LOADCELL_TARING, 0);
	lcd_wait_flags(&rec, CH_LOADCELL_TARED, CH_LOADCELL_TARING);
	double off3 = rec.raw_force * 1e-3 - rec.wob_n;
	assert_true(fabs(off3 - 25.0) < 0.005);
	assert_true(lcd_log_has("requested by SIGUSR1", 100));

	/* a noisy tare (+-2 N: sigma 1.15 N > 0.5 N) is rejected, off3 kept */
	atomic_store(&sn.noise_mn, 2000);
	assert_int_equal(kill(fx.pid, SIGUSR1), 0);
	lcd_wait_flags(&rec, CH_LOADCELL_TARING, 0);
	lcd_wait_flags(&rec, CH_LOADCELL_TARE_REJECTED | CH_LOADCELL_TARED, CH_LOADCELL_TARING);
	assert_true(fabs(rec.raw_force * 1e-3 - rec.wob_n - off3) < 1e-9);
	assert_true(lcd_log_has("tare rejected: spread", 100));
	atomic_store(&sn.noise_mn, 20);
	for (int i = 0; i < 100; i++) {
		lcd_need_rec(&rec);
		assert_true(fabs(rec.raw_force * 1e-3 - rec.wob_n - off3) < 1e-9);
		assert_true(rec.flags & CH_LOADCELL_TARE_REJECTED);
	}
	/* rtloop restarted (a new writer epoch) with tare_seq from 0: a new
	 * baseline, not a request */
	int tares = lcd_log_count("tare: averaging");
	bus_writer_close(fx.cmd);
	fx.cmd = bus_writer_open(fx.inst, CH_CMD, CH_TYPE_CMD, sizeof(struct ch_cmd_rec), NULL);
	assert_non_null(fx.cmd);
	publish_cmd(0);
	assert_true(lcd_log_has("tare_seq 0 taken as the baseline (epoch 2)", WAIT_MS));
	tu_sleep_ms(100);
	assert_int_equal(lcd_log_count("tare: averaging"), tares);
	publish_cmd(1);
	assert_true(lcd_log_has("requested by cmd tare_seq 1", WAIT_MS));
	lcd_wait_flags(&rec, CH_LOADCELL_TARED, CH_LOADCELL_TARING | CH_LOADCELL_TARE_REJECTED);
	const char *sum = lcd_stop(SIGINT);
	assert_non_null(strstr(sum, "tares 4 done 1 rejected (SIGUSR1 2)"));
}

static void test_over_range(void **state)
{
	(void)state;
	lcd_sensor_start(0, 0, 20, 20);
	lcd_start((const char *[]){ "loadcelld.tare_at_start=false", NULL });
	struct ch_loadcell_rec rec;
	lcd_wait_raw(&rec, 0, 20);
	assert_int_equal(rec.flags & ~CH_LOADCELL_STALE, 0);
	/* 600 N > wob_max_n 500 N, for 300 frames */
	atomic_store(&sn.force_mn, 600000);
	lcd_wait_raw(&rec, 600000, 20);
	assert_true(rec.flags & CH_LOADCELL_OVER_RANGE);
	for (int i = 0; i < 300; i++) {
		lcd_need_rec(&rec);
		assert_true(rec.flags & CH_LOADCELL_OVER_RANGE);
	}
	atomic_store(&sn.force_mn, 499000);
	lcd_wait_raw(&rec, 499000, 20);
	assert_int_equal(rec.flags & CH_LOADCELL_OVER_RANGE, 0);
	assert_true(lcd_log_has("back in range", WAIT_MS));
	assert_int_equal(lcd_log_count("over range at sample"), 1); /* once per episode */
	/* the torque: -6 N*m beyond tob_max_nm 5 */
	atomic_store(&sn.torque_unm, -6000000);
	lcd_wait_flags(&rec, CH_LOADCELL_OVER_RANGE, 0);
	assert_true(rec.tob_nm < -5.0);
	atomic_store(&sn.torque_unm, 0);
	lcd_wait_flags(&rec, 0, CH_LOADCELL_OVER_RANGE);
	const char *sum = lcd_stop(SIGTERM);
	assert_non_null(strstr(sum, "over-range episodes 2"));
}

static void test_stale_and_frozen(void **state)
{
	(void)state;
	lcd_sensor_start(10000, 100000, 20, 20);
	lcd_start((const char *[]){ "loadcelld.tare_at_start=false", NULL });
	struct ch_loadcell_rec rec;
	lcd_wait_flags(&rec, 0, CH_LOADCELL_STALE);
	tu_sleep_ms(100);

	/* frames stop */
	atomic_store(&sn.run, 0);
	int64_t last_frame_ns = 0;
	uint32_t counter = 0;
	for (;;) {
		lcd_need_rec(&rec);
		if (rec.flags & CH_LOADCELL_STALE && rec.sample_counter == counter)
			break;
		last_frame_ns = rec.h.t_ns;
		counter = rec.sample_counter;
	}
	int64_t delay = rec.h.t_ns - last_frame_ns;
	printf("silence flagged %.1f ms after the last frame (stale_s %.0f ms)\n", delay * 1e-6,
	       STALE_S * 1e3);
	assert_true(delay >= STALE_NS && delay <= STALE_NS + MARGIN_NS);
	/* the heartbeat goes on while stale */
	int64_t hb = bus_reader_heartbeat_ns(fx.r);
	tu_sleep_ms(100);
	assert_true(bus_reader_heartbeat_ns(fx.r) - hb >= 50 * 1000000LL);
	assert_int_equal(lcd_next_rec(&rec, 100), 0); /* one record per silence */
	assert_true(lcd_log_has("no frame for 0.05 s", 100));
	atomic_store(&sn.run, 1);
	lcd_wait_flags(&rec, 0, CH_LOADCELL_STALE);
	assert_true(lcd_log_has("frames live again", WAIT_MS));

	/* frozen: the sensor repeats its last frame, frames keep coming */
	tu_sleep_ms(100);
	atomic_store(&sn.frozen, 1);
	struct ch_loadcell_rec first = { 0 };
	int repeats = 0;
	for (;;) {
		struct ch_loadcell_rec prev = rec;
		lcd_need_rec(&rec);
		if (rec.raw_force == prev.raw_force && rec.raw_torque == prev.raw_torque) {
			if (!repeats++)
				first = prev;
		} else {
			repeats = 0;
		}
		if (rec.flags & CH_LOADCELL_STALE)
			break;
	}
	assert_true(repeats > 0);
	delay = rec.h.t_ns - first.h.t_ns;
	printf("frozen flagged after %d identical frames, %.1f ms after the first\n",
	       repeats + 1, delay * 1e-6);
	assert_true(delay >= STALE_NS && delay <= STALE_NS + MARGIN_NS);
	assert_true(rec.sample_counter > first.sample_counter); /* frames still counted */
	for (int i = 0; i < 200; i++) {
		lcd_need_rec(&rec);
		assert_true(rec.flags & CH_LOADCELL_STALE);
	}
	assert_true(lcd_log_has("frozen sensor: the same reading", 100));
	assert_int_equal(lcd_log_count("frozen sensor"), 1);
	atomic_store(&sn.frozen, 0);
	lcd_wait_flags(&rec, 0, CH_LOADCELL_STALE);
	const char *sum = lcd_stop(SIGTERM);
	assert_non_null(strstr(sum, "freezes 1"));
}

static void test_garbage_and_error_frames(void **state)
{
	(void)state;
	/* loadcelld on the hub first, so that every frame sent reaches it */
	lcd_start((const char *[]){ "loadcelld.tare_at_start=false", NULL });
	for (int t = 0; t < WAIT_MS && can_hub_clients(&fx.hub) < 1; t += 5)
		tu_sleep_ms(5);
	assert_int_equal(can_hub_clients(&fx.hub), 1);
	lcd_sensor_start(10000, 100000, 20, 20);
	struct ch_loadcell_rec rec;
	lcd_wait_flags(&rec, 0, CH_LOADCELL_STALE);

	struct can_port g;
	char err[CAN_PORT_ERR_MAX];
	if (can_port_open(&g, fx.iface, NULL, 0, err) < 0)
		fail_msg("%s", err);
	/* 0x7A7A7A7A: a value no record may carry */
	const canid_t ids[] = { 0x181, 0x183, 0x582, 0x7FF, 0x082,
				0x182 | CAN_EFF_FLAG, 0x00000182 | CAN_EFF_FLAG | 0x10000 };
	unsigned refused = 0, shorts = 0; /* refused: by the receive filter */
	for (int round = 0; round < 20; round++) {
		for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
			struct can_frame f = lcd_tpdo(ids[i], 0x7A7A7A7A, 0x7A7A7A7A);
			while (can_port_send(&g, &f) == -EAGAIN)
				tu_sleep_ms(1);
			refused++;
		}
		struct can_frame rtr = { .can_id = COB | CAN_RTR_FLAG, .len = 8 };
		assert_int_equal(can_port_send(&g, &rtr), 0);
		refused++;
		struct can_frame sh = lcd_tpdo(COB, 0x7A7A7A7A, 0x7A7A7A7A);
		sh.len = 7;
		assert_int_equal(can_port_send(&g, &sh), 0);
		shorts++;
		tu_sleep_ms(2);
	}
	struct can_frame e;
	can_error_frame(&e, CANE_BUS_OFF);
	assert_int_equal(can_port_send(&g, &e), 0);
	assert_int_equal(can_port_send(&g, &e), 0);
	can_error_frame(&e, CANE_ERROR_PASSIVE);
	for (int i = 0; i < 3; i++)
		assert_int_equal(can_port_send(&g, &e), 0);
	can_error_frame(&e, CANE_WARNING);
	assert_int_equal(can_port_send(&g, &e), 0);
	/* the bus-off is published at once (rtloop trips on it), and ends
	 * after a window of data frames with no further bus error */
	lcd_wait_flags(&rec, CH_LOADCELL_BUS_OFF, 0);
	lcd_wait_flags(&rec, 0, CH_LOADCELL_BUS_OFF);
	assert_true(lcd_log_has("BUS_OFF cleared", WAIT_MS));

	/* frames keep flowing, none of the garbage became a record */
	uint32_t counter = rec.sample_counter;
	int64_t t_start = bus_now_ns();
	for (int i = 0; i < 500; i++) {
		lcd_need_rec(&rec);
		assert_true(rec.raw_force != 0x7A7A7A7A && rec.raw_torque != 0x7A7A7A7A);
		if (rec.sample_counter != counter)
			assert_int_equal(rec.sample_counter, counter + 1);
		counter = rec.sample_counter;
	}
	assert_true(bus_now_ns() - t_start < 5000 * 1000000LL); /* no stall */
	assert_true(lcd_log_has("bus-off (a safety event", WAIT_MS));
	assert_true(lcd_log_has("error-passive (a safety event", WAIT_MS));
	assert_true(lcd_log_has("garbage: a frame of COB-ID 0x182 with 7 bytes", WAIT_MS));
	can_port_close(&g);
	atomic_store(&sn.run, 0);
	tu_sleep_ms(200);
	const char *sum = lcd_stop(SIGTERM);
	char want[256];
	/* as on SocketCAN, where the kernel's filter drops the refused frames
	 * unseen: none of them is garbage (refused: 160 frames sent) */
	assert_int_equal(refused, 160);
	snprintf(want, sizeof want,
		 "frames %llu, garbage %u (other identifiers 0, too short %u), error frames 6 "
		 "(bus-off 2, error-passive 3)",
		 (unsigned long long)atomic_load(&sn.sent), shorts, shorts);
	if (!strstr(sum, want))
		fail_msg("summary lacks \"%s\": %s", want, sum);
}

static void test_hub_gone_and_back(void **state)
{
	(void)state;
	lcd_hub_stop(); /* not there at start: waited for */
	unlink(fx.hub_path);
	lcd_sensor_start(10000, 100000, 20, 20);
	lcd_start((const char *[]){ "loadcelld.tare_at_start=false", NULL });
	assert_true(lcd_log_has("cannot connect", WAIT_MS));
	tu_sleep_ms(300);
	lcd_hub_start();
	struct ch_loadcell_rec rec;
	lcd_wait_flags(&rec, 0, CH_LOADCELL_STALE);
	assert_true(lcd_log_has("first frame", WAIT_MS));

	/* the hub goes away while frames flow */
	lcd_hub_stop();
	assert_true(lcd_log_has("the hub went away", WAIT_MS));
	lcd_wait_flags(&rec, CH_LOADCELL_STALE, 0);
	tu_sleep_ms(500); /* a few failed reconnections */
	assert_int_equal(waitpid(fx.pid, NULL, WNOHANG), 0); /* still running */
	lcd_hub_start();
	assert_true(lcd_log_has("reconnected", WAIT_MS));
	lcd_wait_flags(&rec, 0, CH_LOADCELL_STALE);
	lcd_need_flowing();
	const char *sum = lcd_stop(SIGTERM);
	assert_non_null(strstr(sum, "port opens 2 losses 1"));
}

static int run_status(const char *const *extra, int timeout_ms)
{
	pid_t pid = lcd_spawn(extra);
	int st = tu_wait_child(pid, timeout_ms);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_refusals(void **state)
{
	(void)state;
	/* a bad file: exit 2 with file:line: key */
	FILE *f = fopen(fx.ini, "w");
	assert_non_null(f);
	fputs("[loadcelld]\ninterface = hub:/nowhere\ntare_samples = 0\n", f);
	assert_int_equal(fclose(f), 0);
	const struct tu_spawn_opts lo = { .log_path = fx.log, .stderr_only = true };
	pid_t pid = tu_spawn((const char *[]){ LOADCELLD_BIN, "-c", fx.ini, NULL }, &lo, NULL);
	int st = tu_wait_child(pid, WAIT_MS);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
	char want[160];
	snprintf(want, sizeof want, "loadcelld: %s:3: loadcelld.tare_samples:", fx.ini);
	assert_true(lcd_log_has(want, 100));
	/* overlapping fields: refused before anything starts */
	assert_int_equal(run_status((const char *[]){ "loadcelld.torque_offset=2", NULL }, WAIT_MS),
			 2);
	assert_true(lcd_log_has("overlap", 100));
	assert_int_equal(run_status((const char *[]){ "loadcelld.stale_s=0.0005", NULL }, WAIT_MS),
			 2);
	assert_true(lcd_log_has("stale_s", 100));
	/* SocketCAN on this kernel */
	pid = lcd_spawn((const char *[]){ "loadcelld.interface=can0", NULL });
	st = tu_wait_child(pid, 1500); /* with CAN it keeps retrying: killed */
	if (WIFEXITED(st)) {
		assert_int_equal(WEXITSTATUS(st), 1);
		assert_true(lcd_log_has("this kernel has no CAN sockets", 100));
		assert_true(lcd_log_has("hub:PATH", 100));
	} else {
		assert_true(lcd_log_has("can0", 100));
		printf("this kernel has CAN: can0 is retried with back-off\n");
	}
}

/* Without CAP_IPC_LOCK and with a finite RLIMIT_MEMLOCK (setpriv, prlimit)
 * memory cannot be locked: a warning and a run, or with
 * loadcelld.refuse_degraded exit 2 before the channel is created. */
static void test_degraded(void **state)
{
	(void)state;
	const char *wrap = tu_no_memlock_prefix();
	if (!wrap) {
		skip();
		return;
	}
	char sets[768];
	snprintf(sets, sizeof sets, "--set bus.instance=%s --set loadcelld.interface=%s", fx.inst,
		 fx.iface);
	tu_check_refuses_degraded(wrap, "loadcelld", LOADCELLD_BIN, sets);
	assert_null(bus_reader_open(fx.inst, CH_LOADCELL, CH_TYPE_LOADCELL,
				    sizeof(struct ch_loadcell_rec), BUS_FROM_HEAD));
	assert_int_equal(errno, ENOENT);
	tu_check_runs_degraded(wrap, "loadcelld", LOADCELLD_BIN, sets, "TERM", "Terminated");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_tare_at_start_and_values, lcd_setup, lcd_teardown),
		cmocka_unit_test_setup_teardown(test_tare_requests_and_rejection, lcd_setup, lcd_teardown),
		cmocka_unit_test_setup_teardown(test_over_range, lcd_setup, lcd_teardown),
		cmocka_unit_test_setup_teardown(test_stale_and_frozen, lcd_setup, lcd_teardown),
		cmocka_unit_test_setup_teardown(test_garbage_and_error_frames, lcd_setup, lcd_teardown),
		cmocka_unit_test_setup_teardown(test_hub_gone_and_back, lcd_setup, lcd_teardown),
		cmocka_unit_test_setup_teardown(test_refusals, lcd_setup, lcd_teardown),
		cmocka_unit_test_setup_teardown(test_degraded, lcd_setup, lcd_teardown),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
