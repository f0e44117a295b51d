/*
 * rtctl_sweep.c - `rtctl sweep [--out PLATEAUS.csv] [--timeout S]
 * [--record FILE.csv]`: rtloop's identification sweep on the live rig and
 * the plateau table rigfit reads (offline_plateaus.h: the same columns and
 * writer as `rigsim --offline --plateaus`).
 *
 * How the table is made from the bus: the staircase is laid out by the
 * control library itself (ctl_sweep_start) from rtloop's live sweep
 * parameters (`get`, applied over the configuration), so the set points
 * are exactly rtloop's. The controller moves on from plateau k (ctl record
 * sweep_plateau k -> k + 1, or to idle after the last) at the end of its
 * recording time; so plateau k's recording interval is the last
 * control.sweep_record_s before that change, and its statistics are taken
 * over the interval as the controller takes them: omega2 once per sensor
 * sample (xbee records, link up), omega1 per control cycle while the servo
 * channel is fresh, WOB and TOB per cycle while the load cell is fresh
 * (ctl records), Welford means and sample standard deviations. Times in
 * the table are seconds since the `mode sweep` request.
 *
 * Invariants: a row is complete only when the controller moved past it; a
 * sweep left early (refusal, trip, another mode, timeout, Ctrl-C) keeps
 * its completed rows, writes the table and exits 1 after `mode idle`.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/ctl_sweep.h"
#include "tools/rigsim/offline_plateaus.h"
#include "rtloop/rt_cli.h"
#include "tools/rtctl/rtctl_chan.h"
#include "tools/rtctl/rtctl_help.h"
#include "tools/rtctl/rtctl_rec.h"
#include "tools/rtctl/rtctl_sock.h"

#define POLL_S 0.005
#define MAX_OV 32

struct cyc { /* one control cycle's inputs */
	int64_t t_ns;
	double omega1_rad_s, wob_n, tob_nm;
	bool omega1_ok, load_ok;
};
struct smp { /* one down-hole sample */
	int64_t t_ns;
	double omega2_rad_s;
};

struct buf {
	void *p;
	size_t n, cap, size;
};

static int buf_push(struct buf *b, const void *v)
{
	if (b->n == b->cap) {
		size_t cap = b->cap ? 2 * b->cap : 4096;
		void *p = realloc(b->p, cap * b->size);
		if (!p)
			return -1;
		b->p = p;
		b->cap = cap;
	}
	memcpy((char *)b->p + b->n * b->size, v, b->size);
	b->n++;
	return 0;
}

/* The live sweep parameters: rtloop's `get` reply over the configuration. */
static int live_params(const struct rtctl *x, struct ctl_control_params *out)
{
	static char reply[RTCTL_REPLY_MAX];
	enum rtctl_reply r = rtctl_request(x, "get", reply, sizeof reply);
	if (r == RR_UNREACHABLE)
		return -1;
	if (r == RR_ERROR) {
		fprintf(stderr, "rtctl sweep: rtloop's parameters: %s\n", rtctl_reply_reason(reply));
		return -1;
	}
	const char *ov[MAX_OV];
	size_t nov = 0;
	char *save = NULL;
	for (char *t = strtok_r(reply + 2, " ", &save); t && nov < MAX_OV;
	     t = strtok_r(NULL, " ", &save))
		if (strncmp(t, "control.sweep_", 14) == 0)
			ov[nov++] = t;
	static struct offline_config c;
	char err[CFG_ERR_MAX];
	if (offline_config_load(&c, x->config_path[0] ? x->config_path : NULL, ov, nov, err) < 0) {
		fprintf(stderr, "rtctl sweep: rtloop's sweep parameters over %s: %s\n", x->config_src,
			err);
		return -1;
	}
	if (nov == 0) {
		fprintf(stderr, "rtctl sweep: rtloop's `get` lists no control.sweep_* parameter\n");
		return -1;
	}
	*out = c.ctl.control;
	return 0;
}

static void finish(struct ctl_plateau *p, int64_t t_end_ns, double record_s, int64_t t0_ns,
		   const struct buf *cy, const struct buf *sm)
{
	int64_t t_begin_ns = t_end_ns - (int64_t)llround(record_s * 1e9);
	struct ctl_welford w2 = { 0 }, w1 = { 0 }, ww = { 0 }, wt = { 0 };
	const struct cyc *c = cy->p;
	for (size_t i = 0; i < cy->n; i++) {
		if (c[i].t_ns < t_begin_ns || c[i].t_ns >= t_end_ns)
			continue;
		if (c[i].omega1_ok)
			ctl_welford_add(&w1, c[i].omega1_rad_s);
		if (c[i].load_ok) {
			ctl_welford_add(&ww, c[i].wob_n);
			ctl_welford_add(&wt, c[i].tob_nm);
		}
	}
	const struct smp *s = sm->p;
	for (size_t i = 0; i < sm->n; i++)
		if (s[i].t_ns >= t_begin_ns && s[i].t_ns < t_end_ns)
			ctl_welford_add(&w2, s[i].omega2_rad_s);
	p->t_begin_ns = t_begin_ns - t0_ns;
	p->t_end_ns = t_end_ns - t0_ns;
	p->omega2_mean_rad_s = w2.mean;
	p->omega2_std_rad_s = ctl_welford_std(&w2);
	p->n_omega2 = w2.n;
	p->omega1_mean_rad_s = w1.mean;
	p->omega1_std_rad_s = ctl_welford_std(&w1);
	p->n_omega1 = w1.n;
	p->wob_mean_n = ww.mean;
	p->wob_std_n = ctl_welford_std(&ww);
	p->tob_mean_nm = wt.mean;
	p->tob_std_nm = ctl_welford_std(&wt);
	p->n_load = ww.n;
	p->complete = true;
}

static bool fresh(uint32_t bits, enum ctl_chan ch)
{
	return ((bits >> (2 * ch)) & 3u) == CTL_FRESH;
}

static int write_table(const struct rtctl *x, const char *out, const struct ctl_plateau *t,
		       size_t n)
{
	FILE *f = out ? fopen(out, "w") : stdout;
	if (!f) {
		perror(out);
		return -1;
	}
	char src[200];
	snprintf(src, sizeof src, "rtctl sweep on the live rig (instance %s)", x->instance);
	/* no coupling line: the spring or the rigid coupling mounted on the
	 * rig is not in the bus's data, and the configuration's plant.coupling
	 * describes the emulator's model, not the hardware (rigfit judges each
	 * plateau's steadiness from its speed std either way) */
	int rc = plateaus_write_csv(f, t, n, src, NULL);
	if ((out ? fclose(f) : fflush(f)) != 0)
		rc = -1;
	if (rc < 0)
		fprintf(stderr, "rtctl sweep: %s: write error\n", out ? out : "stdout");
	return rc;
}

int rtctl_sweep(const struct rtctl *x, int argc, char **argv)
{
	struct rtctl_args a;
	if (rtctl_args_parse("sweep", argc, argv, &a) != RTCTL_OK)
		return RTCTL_USAGE;
	const char *out = rtctl_arg_value(&a, "--out"), *rec_path = rtctl_arg_value(&a, "--record");
	const char *tmo = rtctl_arg_value(&a, "--timeout");
	double timeout_s = 0;
	char q[RT_CLI_QUOTE_SIZE];
	if (tmo && (rtctl_parse_seconds(tmo, &timeout_s) < 0 || timeout_s > 86400))
		return rtctl_usage_error("sweep", "--timeout: \"%s\" is not a number of seconds in "
					 "(0, 86400]", rt_cli_quote(q, tmo));
	/* the files first: a sweep takes minutes, a bad path must not wait for its end */
	if (out && rt_cli_output("rtctl sweep", "--out", out) < 0)
		return *out ? RTCTL_FAIL : RTCTL_USAGE;
	if (rec_path && rt_cli_output("rtctl sweep", "--record", rec_path) < 0)
		return *rec_path ? RTCTL_FAIL : RTCTL_USAGE;
	struct ctl_control_params cp;
	if (live_params(x, &cp) < 0)
		return RTCTL_FAIL;
	static struct ctl_sweep sw;
	void *mem = calloc(1, ctl_sweep_bytes());
	if (!mem)
		return RTCTL_FAIL;
	ctl_sweep_init(&sw, mem);
	ctl_sweep_start(&sw, &cp, 0);
	size_t n = sw.n;
	if (!timeout_s)
		timeout_s = 2 * (double)n * (cp.sweep_settle_s + cp.sweep_record_s) + 120;
	struct bus_reader *cr = rtctl_chan_open(x, RC_CTL, BUS_FROM_HEAD);
	struct bus_reader *xr = rtctl_chan_open(x, RC_XBEE, BUS_FROM_HEAD);
	if (!cr || !xr) {
		fprintf(stderr, "rtctl sweep: channel %s: %s\n", cr ? "xbee" : "ctl", bus_errmsg());
		if (cr)
			bus_reader_close(cr);
		free(mem);
		return RTCTL_FAIL;
	}
	rtctl_catch_signals();
	struct rtctl_rec *rec = rec_path ? rtctl_rec_open(x, rec_path, RTCTL_REC_ALL) : NULL;
	int rc = rec_path && !rec ? RTCTL_FAIL : RTCTL_OK;
	static char reply[RTCTL_REPLY_MAX];
	enum rtctl_reply r = rc ? RR_UNREACHABLE : rtctl_request(x, "mode sweep", reply, sizeof reply);
	if (r == RR_ERROR)
		fprintf(stderr, "rtctl sweep: rtloop refused the sweep: %s\n", rtctl_reply_reason(reply));
	if (r != RR_OK)
		rc = RTCTL_FAIL;
	int64_t t0 = bus_now_ns(), deadline = t0 + (int64_t)(timeout_s * 1e9);
	if (rc == RTCTL_OK)
		fprintf(stderr, "rtctl sweep: %zu plateaus (%s), %.1f s settling + %.1f s recording "
				"each; timeout %.0f s\n",
			n, cp.sweep_axial == CTL_SWEEP_AXIAL_FEED ? "feed rates" : "WOB set points",
			cp.sweep_settle_s, cp.sweep_record_s, timeout_s);
	struct buf cy = { .size = sizeof(struct cyc) }, sm = { .size = sizeof(struct smp) };
	bool started = false, done = rc != RTCTL_OK;
	size_t k = 0;
	const char *why = NULL;
	while (!done) {
		struct ch_xbee_rec xb;
		while (bus_reader_next(xr, &xb, NULL) == 1)
			if (started && xb.link_state == CH_XBEE_LINK_UP)
				buf_push(&sm, &(struct smp){ xb.h.t_ns, xb.omega2_rad_s });
		struct ch_ctl_rec c;
		uint64_t lost;
		while (!done && bus_reader_next(cr, &c, &lost) == 1) {
			if (!started) {
				if (c.mode != CTL_MODE_SWEEP)
					continue; /* cycles before the request took effect */
				started = true;
				sm.n = 0;
			}
			if (lost)
				fprintf(stderr, "rtctl sweep: %llu ctl records lost (rtctl was late)\n",
					(unsigned long long)lost);
			if (c.safety != CTL_SAFETY_OK) {
				why = ctl_cause_text((enum ctl_cause)c.cause);
				done = true;
				break;
			}
			bool left = c.mode != CTL_MODE_SWEEP;
			size_t idx = left ? (c.sweep_plateau >= n ? n : k) : c.sweep_plateau;
			for (; k < idx && k < n; k++) {
				finish(&sw.table[k], c.h.t_ns, cp.sweep_record_s, t0, &cy, &sm);
				fprintf(stderr, "rtctl sweep: plateau %zu/%zu: %.1f RPM, %s %.4g: omega2 "
						"%.3f rad/s, WOB %.2f N, TOB %.4f N.m\n",
					k + 1, n, sw.table[k].omega_sp_rad_s * 60 / (2 * M_PI),
					cp.sweep_axial == CTL_SWEEP_AXIAL_FEED ? "feed m/s" : "WOB N",
					cp.sweep_axial == CTL_SWEEP_AXIAL_FEED ? sw.table[k].feed_sp_m_s
									       : sw.table[k].wob_sp_n,
					sw.table[k].omega2_mean_rad_s, sw.table[k].wob_mean_n,
					sw.table[k].tob_mean_nm);
				cy.n = 0;
				sm.n = 0;
			}
			if (left) {
				if (k < n)
					why = "rtloop left sweep mode before the last plateau";
				done = true;
				break;
			}
			struct cyc e = { c.h.t_ns, c.omega1_rad_s, c.wob_n, c.tob_nm,
					 fresh(c.chan_fresh, CTL_CHAN_SERVO),
					 fresh(c.chan_fresh, CTL_CHAN_LOADCELL) };
			if (buf_push(&cy, &e) < 0) {
				why = "out of memory";
				done = true;
			}
		}
		if (rec && rtctl_rec_poll(rec) < 0) {
			why = "the recording failed";
			done = true;
		}
		if (!done && rtctl_interrupted()) {
			why = "interrupted";
			done = true;
		}
		if (!done && bus_now_ns() > deadline) {
			why = "timed out (--timeout)";
			done = true;
		}
		if (!done)
			rtctl_sleep_s(POLL_S);
	}
	if (why) {
		fprintf(stderr, "rtctl sweep: %s after %zu of %zu plateaus: stopping the rig\n", why, k,
			n);
		if (rtctl_request(x, "mode idle", reply, sizeof reply) == RR_ERROR)
			fprintf(stderr, "rtctl sweep: mode idle: %s\n", rtctl_reply_reason(reply));
		rc = RTCTL_FAIL;
	}
	if (r == RR_OK && write_table(x, out, sw.table, n) < 0)
		rc = RTCTL_FAIL;
	if (rtctl_end_recording(rec) < 0)
		rc = RTCTL_FAIL;
	bus_reader_close(cr);
	bus_reader_close(xr);
	free(cy.p);
	free(sm.p);
	free(mem);
	return rc;
}
