/*
 * bench_e2e.c - `make bench-e2e`: the down-hole sample's path through the
 * rig's software. An XBee frame is written to a pty (this program plays
 * the radio); xbeed parses it into an xbee record; rtloop's next cycle uses
 * it in a ctl record. Measured, per frame, from the moment the write(2)
 * that carries the frame's last byte is called (one write per frame):
 *   xbee    until this program sees the xbee record that carries it
 *   ctl     until it sees the first ctl record whose omega2 input is it
 *   stamp   xbeed's own receive time stamp on the record (when the bytes
 *           were delivered to it, before parsing and publishing)
 * Baseline, run before and after in the same invocation: the same frames
 * on a second pty read by a thread of this program blocked in read(2), the
 * kernel's own pty delivery (the floor of the first hop).
 *
 * This program also plays the other devices rtloop needs (servo, loadcell,
 * stepper channels at 1 kHz). Each sample's omega2 is distinct from its
 * neighbours so the ctl record that used it can be told; each frame goes
 * out at another phase of rtloop's 1 ms cycle (spread evenly), so the ctl
 * figures include the wait for the next cycle as the rig would see it. Readers poll every
 * 20 us with a 1 us timer slack: that is the resolution of the xbee and ctl
 * figures. Environment: E2E_FRAMES (default 1500 per phase, at 100 Hz).
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "drivers/xbee/downhole.h"
#include "drivers/xbee/xbee_frame.h"
#include "drivers/xbee/xbee_rx.h"
#include "shm/channels.h"
#include "tests/bench/bench_stats.h"
#include "tools/rigsim/emu_pty.h"

#define POLL_NS 20000
#define FRAME_PERIOD_NS 10000000
#define WAIT_NS 100000000 /* a sample not seen within 100 ms is counted lost */

static char inst[64], dir[128];
static _Atomic int stop_devices;

static int64_t now_ns(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static void sleep_until(int64_t t)
{
	struct timespec ts = { .tv_sec = t / 1000000000, .tv_nsec = t % 1000000000 };
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
		;
}

static double omega_of(uint32_t i)
{
	return (double)(int)(i % 2000) * DH_OMEGA2_LSB; /* 0 .. 20 rad/s, distinct neighbours */
}

/* The wire bytes of sample i (0x90, API mode 2). */
static size_t frame(uint32_t i, uint8_t *wire)
{
	struct dh_sample s = { .version = DH_VERSION, .status = DH_STATUS_GYRO_OK, .counter = i,
			       .omega2_rad_s = omega_of(i), .battery_v = 3.7 };
	uint8_t payload[DH_PAYLOAD_BYTES], data[XB_MAX_DATA];
	dh_encode(&s, payload);
	struct xb_rx rx = { .api_id = XB_RX_ZIGBEE, .src64 = 1, .src16 = 2, .options = 1,
			    .data = payload, .len = DH_PAYLOAD_BYTES };
	size_t len = xb_rx_encode(&rx, data, sizeof data);
	return xb_frame_encode(2, XB_RX_ZIGBEE, data, len, wire, XB_MAX_WIRE);
}

/* 0 .. 1 ms, spread evenly over the frames (a Weyl sequence) */
static int64_t phase_ns(uint32_t i)
{
	return (int64_t)((i * 0.6180339887498949 - (uint64_t)(i * 0.6180339887498949)) * 1e6);
}

static int write_frame(struct emu_pty *p, uint32_t i, int64_t *t_last)
{
	uint8_t wire[XB_MAX_WIRE];
	size_t n = frame(i, wire), off = 0;
	while (off < n) {
		*t_last = now_ns(); /* the write that carries the last byte starts */
		ssize_t w = emu_pty_write(p, wire + off, n - off);
		if (w < 0) {
			fprintf(stderr, "bench-e2e: pty write: %s\n", strerror((int)-w));
			return -1;
		}
		off += (size_t)w;
	}
	return 0;
}

/* ---- baseline: a blocked reader thread on the pty ---- */

struct base {
	int fd;
	struct xb_parser ps;
	int64_t *arrival;
	uint32_t n;
};

static void base_frame(void *arg, const struct xb_frame *f)
{
	struct base *b = arg;
	int64_t t = now_ns();
	struct xb_rx rx;
	struct dh_sample s;
	if (xb_rx_decode(f, &rx) == XB_RX_OK && dh_decode(rx.data, rx.len, &s) == 0 && s.counter < b->n)
		b->arrival[s.counter] = t;
}

static void *base_reader(void *arg)
{
	struct base *b = arg;
	uint8_t buf[256];
	for (;;) {
		ssize_t r = read(b->fd, buf, sizeof buf);
		if (r <= 0)
			return NULL; /* closed: the phase is over */
		xb_parser_feed(&b->ps, buf, (size_t)r, base_frame, b);
	}
}

static int baseline(uint32_t frames, struct bench_pct *out, uint32_t *lost)
{
	char link[192], err[EMU_ERR_MAX];
	snprintf(link, sizeof link, "%s/base-pty", dir);
	struct emu_pty p;
	if (emu_pty_open(&p, link, err) < 0) {
		fprintf(stderr, "bench-e2e: %s\n", err);
		return -1;
	}
	struct base b = { .n = frames, .arrival = calloc(frames, sizeof(int64_t)) };
	int64_t *sent = calloc(frames, sizeof(int64_t));
	b.fd = open(p.slave_path, O_RDONLY | O_NOCTTY);
	if (b.fd < 0 || !b.arrival || !sent) {
		fprintf(stderr, "bench-e2e: %s: %s\n", p.slave_path, strerror(errno));
		return -1;
	}
	xb_parser_init(&b.ps, 2);
	pthread_t th;
	if (pthread_create(&th, NULL, base_reader, &b) != 0) {
		fprintf(stderr, "bench-e2e: pthread_create failed\n");
		return -1;
	}
	int64_t t = now_ns() + FRAME_PERIOD_NS;
	for (uint32_t i = 0; i < frames; i++, t += FRAME_PERIOD_NS) {
		sleep_until(t);
		if (write_frame(&p, i, &sent[i]) < 0)
			return -1;
	}
	sleep_until(now_ns() + WAIT_NS);
	emu_pty_close(&p); /* hang-up: the reader's read returns */
	pthread_join(th, NULL);
	close(b.fd);
	int64_t *lat = calloc(frames, sizeof(int64_t));
	size_t n = 0;
	*lost = 0;
	for (uint32_t i = 0; i < frames; i++) {
		if (b.arrival[i])
			lat[n++] = b.arrival[i] - sent[i];
		else
			(*lost)++;
	}
	bench_pct_compute(lat, n, out);
	free(lat);
	free(sent);
	free(b.arrival);
	return 0;
}

/* ---- the rig: xbeed and rtloop as children, the other devices here ---- */

static void *devices(void *arg)
{
	(void)arg;
	struct bus_writer_opts o = { .capacity = 1024, .gid = (gid_t)-1 };
	struct bus_writer *sv = bus_writer_open(inst, CH_SERVO, CH_TYPE_SERVO, sizeof(struct ch_servo_rec), &o);
	struct bus_writer *lc = bus_writer_open(inst, CH_LOADCELL, CH_TYPE_LOADCELL,
						sizeof(struct ch_loadcell_rec), &o);
	struct bus_writer *st = bus_writer_open(inst, CH_STEPPER, CH_TYPE_STEPPER,
						sizeof(struct ch_stepper_rec), &o);
	if (!sv || !lc || !st) {
		fprintf(stderr, "bench-e2e: device channels: %s\n", bus_errmsg());
		exit(1);
	}
	int64_t t = now_ns();
	while (!atomic_load(&stop_devices)) {
		t += 1000000;
		sleep_until(t);
		int64_t n = now_ns();
		struct ch_servo_rec s = { .h.t_ns = n, .flags = CH_SERVO_ENABLED };
		struct ch_loadcell_rec l = { .h.t_ns = n, .flags = CH_LOADCELL_TARED };
		struct ch_stepper_rec p = { .h.t_ns = n };
		bus_writer_publish(sv, &s, n);
		bus_writer_publish(lc, &l, n);
		bus_writer_publish(st, &p, n);
	}
	bus_writer_close(sv);
	bus_writer_close(lc);
	bus_writer_close(st);
	return NULL;
}

static pid_t spawn(const char *bin, const char *const *sets, const char *logname)
{
	char log[256];
	snprintf(log, sizeof log, "%s/%s", dir, logname);
	pid_t pid = fork();
	if (pid < 0)
		return -1;
	if (pid == 0) {
		int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
		if (fd >= 0) {
			dup2(fd, 1);
			dup2(fd, 2);
		}
		char *argv[32];
		size_t n = 0;
		static char b[256], c[] = "-c", f[] = "config/sim.ini", s[] = "--set";
		snprintf(b, sizeof b, "%s", bin);
		argv[n++] = b;
		argv[n++] = c;
		argv[n++] = f;
		for (size_t i = 0; sets[i] && n < 30; i++) {
			argv[n++] = s;
			memcpy(&argv[n++], &sets[i], sizeof argv[0]);
		}
		argv[n] = NULL;
		execv(bin, argv);
		_exit(127);
	}
	return pid;
}

static struct bus_reader *attach(const char *ch, uint32_t type, uint32_t size)
{
	for (int i = 0; i < 1000; i++) {
		struct bus_reader *r = bus_reader_open(inst, ch, type, size, BUS_FROM_HEAD);
		if (r)
			return r;
		sleep_until(now_ns() + 10000000);
	}
	fprintf(stderr, "bench-e2e: channel %s did not appear in 10 s (logs in %s)\n", ch, dir);
	return NULL;
}

struct e2e_result {
	struct bench_pct xbee, ctl, stamp;
	uint32_t lost_xbee, lost_ctl;
};

static int rig(const char *xbeed, const char *rtloop, uint32_t frames, struct e2e_result *res)
{
	char link[192], err[EMU_ERR_MAX];
	snprintf(link, sizeof link, "%s/xbee-pty", dir);
	struct emu_pty p;
	if (emu_pty_open(&p, link, err) < 0) {
		fprintf(stderr, "bench-e2e: %s\n", err);
		return -1;
	}
	pthread_t dev;
	if (pthread_create(&dev, NULL, devices, NULL) != 0)
		return -1;
	char s_inst[96], s_dev[256], s_sock[256];
	snprintf(s_inst, sizeof s_inst, "bus.instance=%s", inst);
	snprintf(s_dev, sizeof s_dev, "xbeed.device=%s", link);
	snprintf(s_sock, sizeof s_sock, "rtloop.socket_path=%s/rtloop.sock", dir);
	const char *xs[] = { s_inst, s_dev, NULL };
	const char *rs[] = { s_inst, s_sock, NULL };
	pid_t xp = spawn(xbeed, xs, "xbeed.log");
	pid_t rp = spawn(rtloop, rs, "rtloop.log");
	struct bus_reader *xr = attach(CH_XBEE, CH_TYPE_XBEE, sizeof(struct ch_xbee_rec));
	struct bus_reader *cr = xr ? attach(CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec)) : NULL;
	int rc = -1;
	int64_t *lx = calloc(frames, sizeof(int64_t)), *lc = calloc(frames, sizeof(int64_t)),
		*ls = calloc(frames, sizeof(int64_t));
	size_t nx = 0, nc = 0;
	memset(res, 0, sizeof *res);
	if (!cr || !lx || !lc || !ls)
		goto out;
	sleep_until(now_ns() + 500000000); /* both settle */
	struct ch_xbee_rec xrec;
	struct ch_ctl_rec crec;
	while (bus_reader_next(xr, &xrec, NULL) == 1)
		;
	while (bus_reader_next(cr, &crec, NULL) == 1)
		;
	int64_t t = now_ns() + FRAME_PERIOD_NS;
	for (uint32_t i = 0; i < frames; i++, t += FRAME_PERIOD_NS) {
		/* a different phase against rtloop's 1 ms cycle for every frame */
		sleep_until(t + phase_ns(i));
		int64_t sent;
		if (write_frame(&p, i, &sent) < 0)
			goto out;
		double w = omega_of(i);
		bool got_x = false, got_c = false;
		while (now_ns() - sent < WAIT_NS && !(got_x && got_c)) {
			int64_t seen = now_ns();
			while (!got_x && bus_reader_next(xr, &xrec, NULL) == 1)
				if (xrec.sample_counter == i) {
					lx[nx] = seen - sent;
					ls[nx++] = xrec.h.t_ns - sent;
					got_x = true;
				}
			while (got_x && !got_c && bus_reader_next(cr, &crec, NULL) == 1)
				if (crec.omega2_rad_s == w) {
					lc[nc++] = seen - sent;
					got_c = true;
				}
			if (!(got_x && got_c))
				sleep_until(now_ns() + POLL_NS);
		}
		res->lost_xbee += !got_x;
		res->lost_ctl += !got_c;
	}
	bench_pct_compute(lx, nx, &res->xbee);
	bench_pct_compute(ls, nx, &res->stamp);
	bench_pct_compute(lc, nc, &res->ctl);
	rc = 0;
out:
	if (xp > 0)
		kill(xp, SIGTERM);
	if (rp > 0)
		kill(rp, SIGTERM);
	int st;
	if (xp > 0)
		waitpid(xp, &st, 0);
	if (rp > 0)
		waitpid(rp, &st, 0);
	atomic_store(&stop_devices, 1);
	pthread_join(dev, NULL);
	bus_reader_close(xr);
	bus_reader_close(cr);
	emu_pty_close(&p);
	free(lx);
	free(lc);
	free(ls);
	return rc;
}

static void row(const char *name, const struct bench_pct *p, uint32_t lost)
{
	printf("  %-34s %6zu %9.1f %9.1f %9.1f %9.1f %6u\n", name, p->n, (double)p->min / 1e3,
	       (double)p->p50 / 1e3, (double)p->p99 / 1e3, (double)p->max / 1e3, lost);
}

static void cleanup(void)
{
	const char *ch[] = { CH_XBEE, CH_CTL, CH_CMD, CH_SERVO, CH_LOADCELL, CH_STEPPER };
	for (size_t i = 0; i < sizeof ch / sizeof ch[0]; i++)
		bus_unlink(inst, ch[i]);
	char path[256];
	const char *files[] = { "xbeed.log", "rtloop.log" };
	for (size_t i = 0; i < 2; i++) {
		snprintf(path, sizeof path, "%s/%s", dir, files[i]);
		unlink(path);
	}
	rmdir(dir);
}

int main(int argc, char **argv)
{
	if (argc != 3) {
		fprintf(stderr, "usage: bench_e2e XBEED RTLOOP (run from the top of the tree)\n");
		return 2;
	}
	uint32_t frames = 1500;
	const char *e = getenv("E2E_FRAMES");
	if (e && (frames = (uint32_t)strtoul(e, NULL, 10)) < 10) {
		fprintf(stderr, "bench-e2e: E2E_FRAMES: expected a number >= 10, got \"%s\"\n", e);
		return 2;
	}
	if (prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0) < 0)
		fprintf(stderr, "bench-e2e: timer slack: %s (resolution coarser)\n", strerror(errno));
	snprintf(inst, sizeof inst, "e2e%d", (int)getpid());
	snprintf(dir, sizeof dir, "/tmp/rtrig-%s", inst);
	if (mkdir(dir, 0755) < 0) {
		fprintf(stderr, "bench-e2e: mkdir %s: %s\n", dir, strerror(errno));
		return 1;
	}
	struct bench_pct b1, b2;
	uint32_t bl1, bl2;
	struct e2e_result r;
	printf("bench-e2e: %u frames per phase at 100 Hz (0x90, API mode 2, 28 bytes), latency "
	       "from the write(2) of a frame's last byte\n",
	       frames);
	int rc = baseline(frames, &b1, &bl1);
	if (rc == 0)
		rc = rig(argv[1], argv[2], frames, &r);
	if (rc == 0)
		rc = baseline(frames, &b2, &bl2);
	if (rc < 0) {
		fprintf(stderr, "bench-e2e: failed (logs in %s)\n", dir);
		return 1;
	}
	printf("  %-34s %6s %9s %9s %9s %9s %6s\n", "us", "n", "min", "p50", "p99", "max", "lost");
	row("baseline: pty to a blocked read", &b1, bl1);
	row("xbeed: receive stamp", &r.stamp, r.lost_xbee);
	row("xbeed: xbee record seen", &r.xbee, r.lost_xbee);
	row("rtloop: first ctl record using it", &r.ctl, r.lost_ctl);
	row("baseline again", &b2, bl2);
	double base50 = (double)(b1.p50 + b2.p50) / 2, base99 = (double)(b1.p99 + b2.p99) / 2;
	if (base50 > 0)
		printf("ratios to the baseline (mean of both runs): xbee record p50 %.2f p99 %.2f; ctl "
		       "p50 %.2f p99 %.2f\n",
		       (double)r.xbee.p50 / base50, (double)r.xbee.p99 / base99,
		       (double)r.ctl.p50 / base50, (double)r.ctl.p99 / base99);
	cleanup();
	return 0;
}
