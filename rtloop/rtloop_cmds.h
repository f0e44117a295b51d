/*
 * rtloop_cmds.h - what control-socket requests do: each parsed request
 * (sock_parse.h) is checked against the live limits, turned into controller
 * requests, handed to the control cycle through the mailbox, and answered
 * with the controller's verdict; read-only requests (get, status, latency,
 * help) are answered at once from the non-real-time side.
 *
 * Reply lines: "ok <what>" or "error <reason>"; see README "Control socket".
 *
 * Invariants
 *  - Runs in the non-real-time thread only.
 *  - Nothing is posted unless every value of the line passed its checks
 *    (schema type and range, cross-field checks, set-point ranges against
 *    the live parameters): a refused line leaves the state unchanged.
 *  - `live` mirrors the controller's parameters exactly: it starts as the
 *    configuration and becomes a posted parameter set only when the
 *    controller's verdict accepts it (the controller copies the set as is).
 *    Only this thread posts parameter changes, so the mirror cannot drift.
 *  - A request that times out is answered "error timeout ..." and still
 *    collected when its verdict comes (so `live` stays exact).
 */
#ifndef RTRIG_RTLOOP_RTLOOP_CMDS_H
#define RTRIG_RTLOOP_RTLOOP_CMDS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rtloop/ctl_params.h"
#include "rtloop/rt_thread.h"
#include "rtloop/rtloop_mbox.h"
#include "rtloop/sock_parse.h"
#include "shm/bus.h"

#define RTL_REPLY_MAX 16384
#define RTL_PENDING_MAX ((int)RTL_MBOX_SLOTS)

struct rtl_pending {
	bool used;
	int client;               /* sock_server client slot; -1: nobody to answer */
	enum sock_verb verb;
	size_t n;                 /* mailbox slots of this line */
	uint32_t idx[SOCK_MAX_ASSIGN + 1];
	bool done[SOCK_MAX_ASSIGN + 1];
	struct ctl_request verdict[SOCK_MAX_ASSIGN + 1];
	char label[SOCK_MAX_ASSIGN + 1][SOCK_TEXT_MAX]; /* "wob_n=50", "mode wob" */
	int params_at;            /* which of them is the CTL_REQ_PARAMS, or -1 */
	int64_t deadline_ns;
};

struct rtl_cmds {
	struct rtl_mbox *mbox;
	struct ctl_params live;           /* mirror of the controller's parameters */
	const struct cfg_schema *all;     /* every schema of the file (for "not live") */
	size_t nall;
	struct bus_reader *ctl_r;         /* our own ctl channel (status) */
	struct rt_thread *rt;             /* runtime statistics */
	int64_t timeout_ns;
	bool stopping;                    /* shutting down: only estop, get, status, latency */
	struct rtl_pending pend[RTL_PENDING_MAX];
};

void rtl_cmds_init(struct rtl_cmds *x, struct rtl_mbox *mbox, const struct ctl_params *live,
		   const struct cfg_schema *all, size_t nall, struct bus_reader *ctl_r,
		   struct rt_thread *rt, double timeout_s);

/*
 * Handles one request line of client `client`. Returns 0 with reply[] set
 * (answer now), or 1 when the request went to the cycle (answer comes from
 * rtl_cmds_poll()).
 */
int rtl_cmds_line(struct rtl_cmds *x, int client, const char *line, size_t len, int64_t now_ns,
		  char reply[RTL_REPLY_MAX]);

/*
 * Collects verdicts. For each line answered (or timed out) since the last
 * call, answer(arg, client, reply) is called once.
 */
void rtl_cmds_poll(struct rtl_cmds *x, int64_t now_ns,
		   void (*answer)(void *arg, int client, const char *reply), void *arg);

/* Any request in flight? */
bool rtl_cmds_busy(const struct rtl_cmds *x);

/* Posts "mode idle" on the daemon's own behalf (SIGTERM). 0 or -1 (full). */
int rtl_cmds_idle(struct rtl_cmds *x, int64_t now_ns);


#endif
