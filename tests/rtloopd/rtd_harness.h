/*
 * rtd_harness.h - the rtloop daemon's test harness: this process plays the
 * four device channels (xbee, servo, loadcell, stepper) on a bus instance
 * of its own, closing the loop through a small bench model driven by
 * rtloop's `cmd` channel, runs this build's rtloop as a child process, reads
 * every `ctl` record it publishes, and talks to its control socket.
 *
 * The bench model (one step per harness period, 1 ms, integrating over the
 * time really elapsed):
 *   servo     omega1 follows cmd.omega_cmd_rad_s (exactly, or with a lag)
 *   stepper   pos += cmd.feed_m_s * dt; limit switches as set by the test
 *   loadcell  WOB = k_ax * max(0, pos - rock), TOB = tob_per_n * WOB; the
 *             rock face recedes at rock_rate_m_s while WOB > 1 N (drilling)
 *   xbee      every xbee_div steps a new sample: omega2 = omega1 + f(t),
 *             domega2 = f'(t) (f: the test's, default 0), counter + 1
 * Each channel can be silenced (no record, no heartbeat) or closed (its
 * writer gone: the lock is dropped).
 *
 * Invariants: every ctl record is seen exactly once, in order (the harness
 * asserts none was lost); the child is killed and the channels removed at
 * the end of the test even when an assertion fails.
 */
#ifndef RTRIG_TESTS_RTLOOPD_RTD_HARNESS_H
#define RTRIG_TESTS_RTLOOPD_RTD_HARNESS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "rtloop/ctl_types.h"
#include "shm/bus.h"
#include "shm/channels.h"

#define RTD_MAX_SETS 32

/* The rtloop binary the harness starts: by default RTLOOP_BIN, which the
 * build defines for rtd_proc.c as the rtloop of the same build
 * (tests/rtloopd/rtloopd_tests.mk), so SAN=1 and TSAN=1 runs start their own
 * sanitized daemon. There is deliberately no fallback path here: a build
 * that does not pass it fails to compile instead of silently starting
 * build/bin/rtloop. */
extern const char *rtd_rtloop_bin;
#define RTD_ERRBUF (256 * 1024)

struct rtd;
typedef void (*rtd_ctl_fn)(struct rtd *h, const struct ch_ctl_rec *r, void *arg);
typedef void (*rtd_downhole_fn)(double t_s, double *f, double *df);

struct rtd {
	char inst[32];
	char dir[64];
	char sock[108];
	pid_t pid;
	int err_fd;
	char err[RTD_ERRBUF];
	size_t nerr;
	int exit_status;         /* wait status once reaped, else -1 */
	/* channels */
	struct bus_writer *w[CTL_CHAN_COUNT];
	bool silent[CTL_CHAN_COUNT];
	uint32_t flags[CTL_CHAN_COUNT]; /* the servo's and loadcell's driver flags, ORed in */
	struct bus_reader *cmd_r, *ctl_r;
	struct ch_cmd_rec cmd;   /* latest command */
	struct ch_ctl_rec ctl;   /* latest ctl record */
	uint64_t nctl;           /* ctl records seen */
	uint64_t ctl_lost;
	rtd_ctl_fn on_ctl;
	void *on_ctl_arg;
	/* bench model */
	int64_t t0_ns, next_ns, period_ns, last_ns;
	uint64_t k;
	double omega1_rad_s, servo_tau_s;
	double pos_m, rock_m, k_ax_n_m, tob_per_n;
	double rock_rate_m_s;    /* the rock face recedes at this rate while WOB > 1 N */
	bool limit_lower, limit_upper;
	int xbee_div;
	uint32_t xbee_count;
	double omega2_rad_s, domega2_rad_s2;
	rtd_downhole_fn downhole;
	/* control socket */
	int sock_fd;
	char rbuf[65536];
	size_t nr;
};

/*
 * Creates the channels (bench at rest, carriage at pos_m, rock at rock_m)
 * and starts rtloop with config/sim.ini, the harness's instance and socket
 * and the given --set overrides; returns when rtloop's ctl channel is
 * published and its socket answers. Asserts on failure.
 */
void rtd_start(struct rtd *h, const char *tag, double pos_m, double rock_m,
	       const char *const *sets, size_t nsets);

/* rtd_start with rtloop run as uid/gid (setgroups(0), setgid, setuid) and
 * the device channels' segments in group gid, so that uid can read them. */
void rtd_start_as(struct rtd *h, const char *tag, double pos_m, double rock_m,
		  const char *const *sets, size_t nsets, uid_t uid, gid_t gid);

/* Only creates the channels (segment group chan_gid, (gid_t)-1: ours) and
 * the bench (no rtloop). */
void rtd_channels(struct rtd *h, const char *tag, double pos_m, double rock_m, gid_t chan_gid);

/* One harness period: wait for it, step the bench on the latest command,
 * publish the channels, read rtloop's records and stderr. */
void rtd_step(struct rtd *h);
void rtd_run(struct rtd *h, double seconds);
/* Steps until pred(h) or the timeout; true if pred became true. */
bool rtd_until(struct rtd *h, bool (*pred)(const struct rtd *h), double timeout_s);

double rtd_time_s(const struct rtd *h);

/* Sends one request line and steps until its reply; returns the reply
 * (without LF) in a static buffer ("" on timeout, with a cmocka failure). */
const char *rtd_request(struct rtd *h, const char *line);
/* Steps until the next reply line arrives (for requests sent directly). */
const char *rtd_reply(struct rtd *h);
/* The same, failing the test unless the reply starts with "ok". */
const char *rtd_ok(struct rtd *h, const char *line);

/* Drops the writer of channel ch (its lock goes: the channel is dead). */
void rtd_close_channel(struct rtd *h, enum ctl_chan ch);

/* SIGTERM, steps until rtloop exits (timeout_s), returns the wait status
 * (-1 on timeout, after SIGKILL). */
int rtd_stop(struct rtd *h, double timeout_s);

/* Kills rtloop if running, closes everything, removes the channels. */
void rtd_end(struct rtd *h);

/* rtloop's stderr so far (NUL-terminated). */
const char *rtd_stderr(struct rtd *h);

/* Runs rtloop with argv (NULL-terminated, without the program), as uid/gid
 * if uid != (uid_t)-1, waits up to timeout_s; returns the wait status and
 * its stderr+stdout in out. */
int rtd_run_rtloop(const char *const *argv, uid_t uid, gid_t gid, double timeout_s, char *out,
		   size_t outlen);

/* A client of h's control socket in a child as uid with primary gid and
 * the supplementary groups (root needed): with ctl_inst it first tries to
 * attach to that instance's ctl channel ("ctl: ok" or "ctl: <bus error>");
 * then connects ("connect: <reason>" when refused) and sends each line,
 * reading its reply. out (cap bytes, at most RTD_PEER_OUT used) gets the
 * report, one line each; it is printed too. h keeps stepping meanwhile.
 * (rtd_peer.c) */
#define RTD_PEER_OUT 8192
void rtd_peer(struct rtd *h, uid_t uid, gid_t gid, const gid_t *groups, size_t ng,
	      const char *ctl_inst, const char *const *lines, size_t n, char *out, size_t cap);

/* The state a refused request must leave alone: every live parameter
 * ("get") and the ctl record's mode, safety state and set points. */
struct rtd_state {
	char get[8192];
	uint32_t mode, safety;
	double wob_sp, omega_sp;
};
void rtd_snapshot(struct rtd *h, struct rtd_state *s);

/* Makes this thread SCHED_FIFO at prio (quietly nothing without privilege). */
void rtd_realtime(int prio);

/* |got - want| <= tol, else a cmocka failure at the caller's line. */
void rtd_assert_near(double got, double want, double tol, const char *expr, const char *file,
		     int line);
#define rtd_near(got, want, tol)                                                              \
	rtd_assert_near((double)(got), (double)(want), (double)(tol), #got, __FILE__, __LINE__)

/* Internal to the harness (rtd_harness.c / rtd_proc.c). */
void rtd_collect_stderr(struct rtd *h);
void rtd_close_all(struct rtd *h);

#endif
