/*
 * rtloop_report.c - get, status, latency and help answers (see
 * rtloop_report.h).
 */
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/rtloop_report.h"
#include "rtloop/sock_parse.h"
#include "shm/channels.h"

/* Appends to out[0..n) at *len; marks truncation with "...". */
static void add(char *out, size_t n, size_t *len, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));
static void add(char *out, size_t n, size_t *len, const char *fmt, ...)
{
	if (*len >= n)
		return;
	va_list ap;
	va_start(ap, fmt);
	int w = vsnprintf(out + *len, n - *len, fmt, ap);
	va_end(ap);
	if (w < 0)
		return;
	if ((size_t)w >= n - *len) {
		*len = n;
		if (n > 4)
			memcpy(out + n - 4, "...", 4);
		return;
	}
	*len += (size_t)w;
}

void rtl_fmt_double(char *buf, size_t n, double v)
{
	snprintf(buf, n, "%.15g", v);
	if (strtod(buf, NULL) != v)
		snprintf(buf, n, "%.17g", v);
}

void rtl_fmt_key(const struct cfg_key *k, const void *target, char *buf, size_t n)
{
	const char *f = (const char *)target + k->offset;
	switch (k->type) {
	case CFG_DOUBLE: {
		double d;
		memcpy(&d, f, sizeof d);
		rtl_fmt_double(buf, n, d);
		return;
	}
	case CFG_INT: {
		int i;
		memcpy(&i, f, sizeof i);
		snprintf(buf, n, "%d", i);
		return;
	}
	case CFG_BOOL: {
		bool b;
		memcpy(&b, f, sizeof b);
		snprintf(buf, n, "%s", b ? "true" : "false");
		return;
	}
	case CFG_STRING:
		snprintf(buf, n, "%s", f);
		return;
	case CFG_ENUM: {
		int i;
		memcpy(&i, f, sizeof i);
		snprintf(buf, n, "%s", i >= 0 ? k->choices[i] : "?");
		return;
	}
	}
	snprintf(buf, n, "?");
}

void rtl_report_get(const struct ctl_params *p, const char *key, char *out, size_t n)
{
	size_t nk, len = 0;
	const struct cfg_key *keys = ctl_params_keys(&nk);
	char v[64];
	add(out, n, &len, "ok");
	bool found = false;
	for (size_t i = 0; i < nk; i++) {
		char name[128];
		snprintf(name, sizeof name, "%s.%s", keys[i].section, keys[i].key);
		if (key && *key && strcmp(name, key))
			continue;
		rtl_fmt_key(&keys[i], p, v, sizeof v);
		add(out, n, &len, " %s=%s", name, v);
		found = true;
	}
	if (!found)
		snprintf(out, n,
			 "error get: unknown live parameter \"%s\" (get without a key lists them "
			 "all)",
			 key);
}

static const char *fresh_of(uint32_t bits, int ch)
{
	return ctl_fresh_name((enum ctl_fresh)((bits >> (2 * ch)) & 3u));
}

void rtl_report_status(struct bus_reader *ctl_r, struct rt_thread *rt, char *out, size_t n)
{
	struct ch_ctl_rec r;
	if (bus_reader_latest(ctl_r, &r) != 1) {
		snprintf(out, n, "error status: the control cycle has not published yet");
		return;
	}
	struct rt_status st;
	bool have = rt_thread_status(rt, &st);
	const char *why;
	bool degraded = rt_thread_degraded(rt, &why);
	size_t len = 0;
	add(out, n, &len, "ok t_s=%.6f cycle=%llu mode=%s safety=%s cause=%s trips=%u",
	    (double)r.h.t_ns * 1e-9, (unsigned long long)r.cycle,
	    ctl_mode_name((enum ctl_mode)r.mode), ctl_safety_name((enum ctl_safety)r.safety),
	    ctl_cause_name((enum ctl_cause)r.cause), r.trips);
	add(out, n, &len, " alarms=");
	if (!r.alarms)
		add(out, n, &len, "none");
	for (uint32_t b = r.alarms, first = 1; b; b &= b - 1, first = 0)
		add(out, n, &len, "%s%s", first ? "" : ",", ctl_alarm_name(b & -b));
	add(out, n, &len,
	    " feed_m_s=%.6g omega_cmd_rad_s=%.6g omega1_rad_s=%.6g omega2_rad_s=%.6g "
	    "wob_n=%.6g tob_nm=%.6g pos_m=%.6g wob_setpoint_n=%.6g omega_setpoint_rad_s=%.6g "
	    "sss=%.4g windup_rad=%.4g contacts=%u",
	    r.feed_m_s, r.omega_cmd_rad_s, r.omega1_rad_s, r.omega2_rad_s, r.wob_n, r.tob_nm,
	    r.pos_m, r.wob_setpoint_n, r.omega_setpoint_rad_s, r.sss, r.windup_rad,
	    r.windup_contacts);
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		add(out, n, &len, " %s=%s", ctl_chan_name((enum ctl_chan)ch), fresh_of(r.chan_fresh, ch));
	add(out, n, &len, " rt=%s memlock=%s dma=%s overruns=%llu latency_max_us=%.1f rt_tid=%d",
	    degraded ? "degraded" : "fifo", r.rt_flags & CH_RT_MEMLOCK ? "yes" : "no",
	    r.rt_flags & CH_RT_DMA ? "yes" : "no",
	    have ? (unsigned long long)st.overruns : 0ULL,
	    have ? (double)st.max_latency_ns * 1e-3 : NAN, (int)rt_thread_tid(rt));
}

void rtl_report_latency(struct rt_thread *rt, bool bins, char *out, size_t n)
{
	static struct rt_hist_snap lat, comp; /* 16 KiB each; this thread only */
	rt_thread_hists(rt, &lat, &comp);
	struct rt_status st;
	bool have = rt_thread_status(rt, &st);
	uint64_t total = rt_hist_total(&lat);
	size_t len = 0;
	if (!total) {
		snprintf(out, n, "error latency: no cycle measured yet");
		return;
	}
	add(out, n, &len,
	    "ok cycles=%llu min_us=%.1f avg_us=%.2f max_us=%.1f p50_us=%lld p99_us=%lld "
	    "p99.9_us=%lld overflow=%llu overruns=%llu",
	    (unsigned long long)total, (double)lat.min_ns * 1e-3, rt_hist_mean_ns(&lat) * 1e-3,
	    (double)lat.max_ns * 1e-3, (long long)rt_hist_quantile_ns(&lat, 0.5) / 1000,
	    (long long)rt_hist_quantile_ns(&lat, 0.99) / 1000,
	    (long long)rt_hist_quantile_ns(&lat, 0.999) / 1000,
	    (unsigned long long)lat.overflow, have ? (unsigned long long)st.overruns : 0ULL);
	add(out, n, &len, " compute_p50_us=%.1f compute_p99_us=%.1f compute_max_us=%.1f",
	    (double)rt_hist_quantile_ns(&comp, 0.5) * 1e-3,
	    (double)rt_hist_quantile_ns(&comp, 0.99) * 1e-3, (double)comp.max_ns * 1e-3);
	if (!bins)
		return;
	add(out, n, &len, " bins=");
	bool first = true;
	for (int i = 0; i < RT_HIST_BINS; i++) {
		if (!lat.bins[i])
			continue;
		add(out, n, &len, "%s%d:%llu", first ? "" : ",", i, (unsigned long long)lat.bins[i]);
		first = false;
	}
	if (lat.overflow)
		add(out, n, &len, "%sover:%llu", first ? "" : ",", (unsigned long long)lat.overflow);
}

void rtl_report_help(char *out, size_t n)
{
	snprintf(out, n,
		 "ok verbs: %s; mode idle|open-loop|wob|feedback|sweep; set NAME=VALUE ... "
		 "(top_rpm top_rad_s wob_n feed_mm_s feed_m_s, or section.key of [control] "
		 "[telemetry] [safety] [rig]); get [section.key]; latency [bins]",
		 sock_verbs);
}
