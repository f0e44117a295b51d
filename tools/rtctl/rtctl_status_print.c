/*
 * rtctl_status_print.c - a snapshot as text for operators and as one JSON
 * object for programs (see rtctl_snap.h).
 *
 * Invariants: both forms carry the same facts; the JSON is valid whatever
 * the values (non-finite numbers are null, strings are escaped); a value
 * whose channel has no record is "-" in text and null in JSON; values of a
 * stale or dead channel are still shown (its state says how far to trust
 * them).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rtloop/ctl_types.h"
#include "tools/rtctl/rtctl_snap.h"

#define RPM_PER_RAD_S (60.0 / (2 * M_PI))

static void json_str(FILE *f, const char *s)
{
	fputc('"', f);
	for (; *s; s++) {
		unsigned char c = (unsigned char)*s;
		if (c == '"' || c == '\\')
			fprintf(f, "\\%c", c);
		else if (c < 0x20)
			fprintf(f, "\\u%04x", c);
		else
			fputc(c, f);
	}
	fputc('"', f);
}

static void json_num(FILE *f, bool have, double v)
{
	if (have && isfinite(v))
		fprintf(f, "%.9g", v);
	else
		fputs("null", f);
}

static void text_num(FILE *f, bool have, double v, int decimals, const char *unit)
{
	if (have)
		fprintf(f, "%.*f %s", decimals, v, unit);
	else
		fputs("-", f);
}

static void alarms_text(FILE *f, uint32_t a)
{
	if (!a)
		fputs("none", f);
	for (uint32_t b = a, first = 1; b; b &= b - 1, first = 0)
		fprintf(f, "%s%s", first ? "" : ",", ctl_alarm_name(b & -b));
}

void rtctl_snap_print_text(const struct rtctl *x, const struct rtctl_snap *s, FILE *f)
{
	fprintf(f, "rtrig status: instance %s, config %s, rtloop socket %s\n", x->instance,
		x->config_src, x->socket_path);
	fprintf(f, "%-9s %-7s %13s %6s %8s %10s %9s\n", "channel", "state", "heartbeat_s", "epoch",
		"pid", "records", "window_s");
	for (int ch = 0; ch < RC_COUNT; ch++) {
		const struct rtctl_liveness *l = &s->live[ch];
		const char *name = rtctl_chan_info((enum rtctl_ch)ch)->name;
		if (l->state == RL_MISSING) {
			fprintf(f, "%-9s %-7s %s\n", name, "missing",
				s->err[ch][0]	  ? s->err[ch]
				: ch == RC_TRUTH ? "(rigsim's ground truth: emulated rig only)"
						 : "(never started on this instance)");
			continue;
		}
		fprintf(f, "%-9s %-7s %13.3f %6u %8d %10llu %9.3f\n", name, rtctl_live_name(l->state),
			l->heartbeat_age_s, l->epoch, (int)l->pid, (unsigned long long)l->head,
			(double)x->window_ns[ch] * 1e-9);
	}
	const bool hx = s->have[RC_XBEE], hs = s->have[RC_SERVO], hl = s->have[RC_LOADCELL],
		   hp = s->have[RC_STEPPER], hc = s->have[RC_CTL];
	fputs("\ntop drive   omega1 ", f);
	text_num(f, hs, s->servo.omega1_rad_s, 3, "rad/s");
	fputs(" (", f);
	text_num(f, hs, s->servo.omega1_rad_s * RPM_PER_RAD_S, 1, "RPM");
	fputs("), commanded ", f);
	text_num(f, hs, s->servo.omega1_cmd_rad_s, 3, "rad/s");
	fputs("\nbit         omega2 ", f);
	text_num(f, hx, s->xbee.omega2_rad_s, 3, "rad/s");
	fputs(" (", f);
	text_num(f, hx, s->xbee.omega2_rad_s * RPM_PER_RAD_S, 1, "RPM");
	fputs(")\nload cell   WOB ", f);
	text_num(f, hl, s->loadcell.wob_n, 2, "N");
	fputs(", TOB ", f);
	text_num(f, hl, s->loadcell.tob_nm, 4, "N.m");
	fputs("\nlead screw  feed ", f);
	text_num(f, hp, s->stepper.feed_m_s * 1e3, 4, "mm/s");
	fputs(", position ", f);
	text_num(f, hp, s->stepper.pos_m * 1e3, 4, "mm");
	fputc('\n', f);
	if (!hc) {
		fputs("rtloop      no ctl record: rtloop has not run on this instance\n", f);
		return;
	}
	const struct ch_ctl_rec *c = &s->ctl;
	fprintf(f, "rtloop      mode %s, safety %s, trips %u, last cause %s (%s)\n",
		ctl_mode_name((enum ctl_mode)c->mode), ctl_safety_name((enum ctl_safety)c->safety),
		c->trips, ctl_cause_name((enum ctl_cause)c->cause),
		ctl_cause_text((enum ctl_cause)c->cause));
	fputs("            alarms ", f);
	alarms_text(f, c->alarms);
	fprintf(f, "\nloop        wake-up latency %.1f us (max %.1f us), compute %.1f us, overruns "
		   "%llu, %s\n",
		(double)c->wakeup_latency_ns * 1e-3, (double)c->wakeup_max_ns * 1e-3,
		(double)c->compute_ns * 1e-3, (unsigned long long)c->overruns,
		c->rt_flags & CH_RT_FIFO ? "SCHED_FIFO" : "degraded (no real-time scheduling)");
	fprintf(f, "SSS         %.3f (torque %.3f; rtloop's sliding window), windup %.1f deg, "
		   "end-stop contacts %u\n",
		c->sss, c->sss_tob, c->windup_rad * 180 / M_PI, c->windup_contacts);
}

void rtctl_snap_print_json(const struct rtctl *x, const struct rtctl_snap *s, FILE *f)
{
	fputs("{\"instance\":", f);
	json_str(f, x->instance);
	fputs(",\"config\":", f);
	json_str(f, x->config_src);
	fputs(",\"socket\":", f);
	json_str(f, x->socket_path);
	fprintf(f, ",\"t_s\":%.6f,\"all_alive\":%s,\"channels\":{", (double)s->t_ns * 1e-9,
		rtctl_snap_all_alive(s) ? "true" : "false");
	for (int ch = 0; ch < RC_COUNT; ch++) {
		const struct rtctl_liveness *l = &s->live[ch];
		fprintf(f, "%s\"%s\":{\"state\":\"%s\",\"heartbeat_age_s\":", ch ? "," : "",
			rtctl_chan_info((enum rtctl_ch)ch)->name, rtctl_live_name(l->state));
		json_num(f, l->state != RL_MISSING, l->heartbeat_age_s);
		fprintf(f, ",\"window_s\":%.6f", (double)x->window_ns[ch] * 1e-9);
		if (l->state != RL_MISSING)
			fprintf(f, ",\"epoch\":%u,\"pid\":%d,\"records\":%llu", l->epoch, (int)l->pid,
				(unsigned long long)l->head);
		if (s->err[ch][0]) {
			fputs(",\"error\":", f);
			json_str(f, s->err[ch]);
		}
		fputc('}', f);
	}
	fputs("},\"omega1_rad_s\":", f);
	json_num(f, s->have[RC_SERVO], s->servo.omega1_rad_s);
	fputs(",\"omega1_cmd_rad_s\":", f);
	json_num(f, s->have[RC_SERVO], s->servo.omega1_cmd_rad_s);
	fputs(",\"omega2_rad_s\":", f);
	json_num(f, s->have[RC_XBEE], s->xbee.omega2_rad_s);
	fputs(",\"wob_n\":", f);
	json_num(f, s->have[RC_LOADCELL], s->loadcell.wob_n);
	fputs(",\"tob_nm\":", f);
	json_num(f, s->have[RC_LOADCELL], s->loadcell.tob_nm);
	fputs(",\"feed_m_s\":", f);
	json_num(f, s->have[RC_STEPPER], s->stepper.feed_m_s);
	fputs(",\"pos_m\":", f);
	json_num(f, s->have[RC_STEPPER], s->stepper.pos_m);
	fputs(",\"rtloop\":", f);
	if (!s->have[RC_CTL]) {
		fputs("null}\n", f);
		return;
	}
	const struct ch_ctl_rec *c = &s->ctl;
	fputs("{\"mode\":", f);
	json_str(f, ctl_mode_name((enum ctl_mode)c->mode));
	fputs(",\"safety\":", f);
	json_str(f, ctl_safety_name((enum ctl_safety)c->safety));
	fputs(",\"cause\":", f);
	json_str(f, ctl_cause_name((enum ctl_cause)c->cause));
	fputs(",\"cause_text\":", f);
	json_str(f, ctl_cause_text((enum ctl_cause)c->cause));
	fprintf(f, ",\"trips\":%u,\"alarms\":[", c->trips);
	for (uint32_t b = c->alarms, first = 1; b; b &= b - 1, first = 0) {
		fputs(first ? "" : ",", f);
		json_str(f, ctl_alarm_name(b & -b));
	}
	fputs("],\"sss\":", f);
	json_num(f, true, c->sss);
	fputs(",\"sss_tob\":", f);
	json_num(f, true, c->sss_tob);
	fputs(",\"windup_rad\":", f);
	json_num(f, true, c->windup_rad);
	fprintf(f,
		",\"windup_contacts\":%u,\"wakeup_latency_us\":%.3f,\"wakeup_max_us\":%.3f,"
		"\"compute_us\":%.3f,\"overruns\":%llu,\"rt\":\"%s\",\"cycle\":%llu}}\n",
		c->windup_contacts, (double)c->wakeup_latency_ns * 1e-3,
		(double)c->wakeup_max_ns * 1e-3, (double)c->compute_ns * 1e-3,
		(unsigned long long)c->overruns, c->rt_flags & CH_RT_FIFO ? "fifo" : "degraded",
		(unsigned long long)c->cycle);
}
