/*
 * scenario.c - the scenario file reader (format in scenario.h). Invariant:
 * a scenario is accepted whole or refused with the first problem's
 * file:line; values are converted to SI here and nowhere else.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/rigsim/scenario.h"

#define LINE_MAX_BYTES 1024

struct setkey {
	const char *name;
	enum scn_kind kind;
	double to_si;          /* value * to_si = SI */
	double min_si, max_si; /* range, SI */
	const char *range;     /* as the user writes it */
};

static const struct setkey setkeys[] = {
	{ "top_rpm", SCN_TOP_SPEED, 2.0 * M_PI / 60.0, -2000 * 2 * M_PI / 60, 2000 * 2 * M_PI / 60,
	  "-2000..2000 RPM" },
	{ "top_rad_s", SCN_TOP_SPEED, 1.0, -2000 * 2 * M_PI / 60, 2000 * 2 * M_PI / 60,
	  "-209.4..209.4 rad/s" },
	{ "wob_n", SCN_WOB, 1.0, 0, 10000, "0..10000 N" },
	{ "feed_mm_s", SCN_FEED, 1e-3, -1, 1, "-1000..1000 mm/s" },
	{ "feed_m_s", SCN_FEED, 1.0, -1, 1, "-1..1 m/s" },
};

const char *scn_kind_name(enum scn_kind k)
{
	static const char *const names[] = { "phase", "mode",  "top speed", "wob",
					     "feed",  "param", "estop",     "reset", "end" };
	return (unsigned)k < sizeof names / sizeof names[0] ? names[k] : "?";
}

struct reader {
	const char *path;
	int line;
	char *err;
	struct scn *s;
	size_t cap;
};

static int failf(struct reader *R, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int failf(struct reader *R, const char *fmt, ...)
{
	int n = snprintf(R->err, SCN_ERR_MAX, "%s:%d: ", R->path, R->line);
	va_list ap;
	va_start(ap, fmt);
	if (n > 0 && n < SCN_ERR_MAX)
		vsnprintf(R->err + n, SCN_ERR_MAX - (size_t)n, fmt, ap);
	va_end(ap);
	return -1;
}

static int push(struct reader *R, const struct scn_event *e)
{
	if (R->s->n == SCN_MAX_EVENTS)
		return failf(R, "more than %d events", SCN_MAX_EVENTS);
	if (R->s->n == R->cap) {
		size_t cap = R->cap ? 2 * R->cap : 64;
		struct scn_event *ev = realloc(R->s->ev, cap * sizeof *ev);
		if (!ev)
			return failf(R, "out of memory");
		R->s->ev = ev;
		R->cap = cap;
	}
	R->s->ev[R->s->n++] = *e;
	return 0;
}

static int name_ok(const char *s)
{
	if (!*s)
		return 0;
	for (; *s; s++)
		if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') ||
		      (*s >= '0' && *s <= '9') || *s == '-' || *s == '_'))
			return 0;
	return 1;
}

static int parse_set(struct reader *R, struct scn_event *e, char *arg)
{
	char *eq = strchr(arg, '=');
	if (!eq)
		return failf(R, "set: expected key=value, got \"%s\"", arg);
	*eq = '\0';
	const char *val = eq + 1;
	for (size_t i = 0; i < sizeof setkeys / sizeof setkeys[0]; i++) {
		if (strcmp(arg, setkeys[i].name))
			continue;
		char *end;
		errno = 0;
		double v = strtod(val, &end);
		double si = v * setkeys[i].to_si;
		if (!*val || *end || errno || !isfinite(v) || si < setkeys[i].min_si - 1e-9 ||
		    si > setkeys[i].max_si + 1e-9)
			return failf(R, "set %s: expected a number in %s, got \"%s\"", arg,
				     setkeys[i].range, val);
		e->kind = setkeys[i].kind;
		e->value = si;
		return push(R, e);
	}
	return failf(R, "set: unknown key \"%s\" (keys: top_rpm, top_rad_s, wob_n, feed_mm_s, "
			"feed_m_s)",
		     arg);
}

static int parse_line(struct reader *R, char *line)
{
	char *hash = strchr(line, '#');
	if (hash)
		*hash = '\0';
	char *save = NULL;
	char *ts = strtok_r(line, " \t\r\n", &save);
	if (!ts)
		return 0; /* blank or comment */
	if (R->s->end_ns >= 0)
		return failf(R, "event after `end` (line of `end` must be the last event)");
	char *end;
	errno = 0;
	double t_s = strtod(ts, &end);
	if (*end || errno || !isfinite(t_s) || t_s < 0 || t_s > 1e6)
		return failf(R, "expected a time in seconds (0..1000000) first, got \"%s\"", ts);
	struct scn_event e = { .t_ns = llround(t_s * 1e9), .line = R->line };
	if (R->s->n && e.t_ns < R->s->ev[R->s->n - 1].t_ns)
		return failf(R, "time %.9g s is before the previous event's (times must not go "
				"backwards)",
			     t_s);
	char *verb = strtok_r(NULL, " \t\r\n", &save);
	if (!verb)
		return failf(R, "expected a verb after the time (phase, mode, set, param, estop, "
				"reset, end)");
	char *arg = strtok_r(NULL, " \t\r\n", &save);
	if (!strcmp(verb, "set")) {
		if (!arg)
			return failf(R, "set: expected key=value");
		for (; arg; arg = strtok_r(NULL, " \t\r\n", &save))
			if (parse_set(R, &e, arg) < 0)
				return -1;
		return 0;
	}
	char *extra = arg ? strtok_r(NULL, " \t\r\n", &save) : NULL;
	if (extra)
		return failf(R, "%s: unexpected \"%s\"", verb, extra);
	if (!strcmp(verb, "phase")) {
		if (!arg || !name_ok(arg) || strlen(arg) >= SCN_TEXT_MAX)
			return failf(R, "phase: expected a name of letters, digits, '-' or '_'");
		e.kind = SCN_PHASE;
		snprintf(e.text, sizeof e.text, "%s", arg);
	} else if (!strcmp(verb, "mode")) {
		if (!arg || ctl_mode_parse(arg, &e.mode) < 0)
			return failf(R, "mode: expected idle, open-loop, wob, feedback or sweep, got "
					"\"%s\"",
				     arg ? arg : "");
		e.kind = SCN_MODE;
	} else if (!strcmp(verb, "param")) {
		char *eq = arg ? strchr(arg, '=') : NULL;
		char *dot = arg ? strchr(arg, '.') : NULL;
		if (!arg || !eq || !dot || dot > eq || strlen(arg) >= SCN_TEXT_MAX)
			return failf(R, "param: expected section.key=value");
		e.kind = SCN_PARAM;
		snprintf(e.text, sizeof e.text, "%s", arg);
	} else if (!strcmp(verb, "estop") || !strcmp(verb, "reset") || !strcmp(verb, "end")) {
		if (arg)
			return failf(R, "%s takes no argument, got \"%s\"", verb, arg);
		e.kind = !strcmp(verb, "estop") ? SCN_ESTOP
			 : !strcmp(verb, "reset") ? SCN_RESET
						  : SCN_END;
		if (e.kind == SCN_END) {
			if (e.t_ns == 0)
				return failf(R, "end at 0 s: a scenario must last");
			R->s->end_ns = e.t_ns;
		}
	} else {
		return failf(R, "unknown verb \"%s\" (phase, mode, set, param, estop, reset, end)",
			     verb);
	}
	return push(R, &e);
}

int scn_load(const char *path, struct scn *s, char err[SCN_ERR_MAX])
{
	memset(s, 0, sizeof *s);
	s->end_ns = -1;
	snprintf(s->path, sizeof s->path, "%s", path);
	struct reader R = { .path = path, .err = err, .s = s };
	err[0] = '\0';
	FILE *f = fopen(path, "r");
	if (!f) {
		snprintf(err, SCN_ERR_MAX, "%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	char *line = NULL;
	size_t cap = 0;
	ssize_t len;
	int rc = 0;
	while (rc == 0 && (len = getline(&line, &cap, f)) >= 0) {
		R.line++;
		if (len > LINE_MAX_BYTES) {
			rc = failf(&R, "line is %zd bytes, longer than the %d allowed", len,
				   LINE_MAX_BYTES);
			break;
		}
		for (ssize_t i = 0; i < len; i++) {
			unsigned char u = (unsigned char)line[i];
			if ((u < 0x20 && u != '\t' && u != '\r' && u != '\n') || u == 0x7f) {
				rc = failf(&R, "binary data (byte 0x%02x at column %zd)", u, i + 1);
				break;
			}
		}
		if (rc == 0)
			rc = parse_line(&R, line);
	}
	free(line);
	if (rc == 0 && ferror(f)) {
		snprintf(err, SCN_ERR_MAX, "%s: read error: %s", path, strerror(errno));
		rc = -1;
	}
	fclose(f);
	if (rc == 0 && s->end_ns < 0) {
		snprintf(err, SCN_ERR_MAX, "%s: no `end` event: say when the run ends (`<t> end`)",
			 path);
		rc = -1;
	}
	if (rc < 0)
		scn_free(s);
	return rc;
}

void scn_free(struct scn *s)
{
	free(s->ev);
	s->ev = NULL;
	s->n = 0;
}

int scn_request(const struct scn_event *e, char *buf, size_t n)
{
	int w;
	switch (e->kind) {
	case SCN_MODE: w = snprintf(buf, n, "mode %s", ctl_mode_name(e->mode)); break;
	case SCN_TOP_SPEED: w = snprintf(buf, n, "set top_rad_s=%.17g", e->value); break;
	case SCN_WOB: w = snprintf(buf, n, "set wob_n=%.17g", e->value); break;
	case SCN_FEED: w = snprintf(buf, n, "set feed_m_s=%.17g", e->value); break;
	case SCN_PARAM: w = snprintf(buf, n, "set %s", e->text); break;
	case SCN_ESTOP: w = snprintf(buf, n, "estop"); break;
	case SCN_RESET: w = snprintf(buf, n, "reset"); break;
	default: return 0;
	}
	return w >= 0 && (size_t)w < n ? 1 : -1;
}
