/*
 * scenario.h - scenario files (config/scenarios/NAME.scn): timed mode changes,
 * set points, parameter changes and named phases, read once into an array
 * of events. The offline simulator plays them against the control library;
 * the live rig (rtctl run) plays the same files over the control socket.
 *
 * Format: one event per line, `<time_s> <verb> [arguments]`, times in
 * seconds from the start, non-decreasing; `#` starts a comment.
 *
 *   <t> phase <name>                   a summary phase starts (letters,
 *                                      digits, '-', '_'); before the first,
 *                                      the phase is "start"
 *   <t> mode <idle|open-loop|wob|feedback|sweep>
 *   <t> set <key>=<value> ...          set points: top_rpm or top_rad_s,
 *                                      wob_n, feed_mm_s or feed_m_s
 *   <t> param <section>.<key>=<value>  a live parameter change, checked
 *                                      against the configuration schema
 *   <t> estop | reset
 *   <t> end                            the end of the run: required, last
 *
 * Invariants: events are sorted by time (ties keep file order); every value
 * is stored in SI; a file that breaks any rule is refused whole with
 * "file:line: problem".
 */
#ifndef RTRIG_RIGSIM_SCENARIO_H
#define RTRIG_RIGSIM_SCENARIO_H

#include <stddef.h>
#include <stdint.h>

#include "rtloop/ctl_types.h"

#define SCN_ERR_MAX 512
#define SCN_TEXT_MAX 128
#define SCN_MAX_EVENTS 100000

enum scn_kind {
	SCN_PHASE,     /* text: phase name */
	SCN_MODE,      /* mode */
	SCN_TOP_SPEED, /* value: rad/s */
	SCN_WOB,       /* value: N */
	SCN_FEED,      /* value: m/s */
	SCN_PARAM,     /* text: "section.key=value" */
	SCN_ESTOP,
	SCN_RESET,
	SCN_END,
};

struct scn_event {
	int64_t t_ns;
	enum scn_kind kind;
	int line;
	enum ctl_mode mode;
	double value;
	char text[SCN_TEXT_MAX];
};

struct scn {
	struct scn_event *ev;
	size_t n;
	int64_t end_ns;
	char path[256];
};

/* Reads path into s. 0, or -1 with err set ("file:line: problem"). */
int scn_load(const char *path, struct scn *s, char err[SCN_ERR_MAX]);
void scn_free(struct scn *s);

const char *scn_kind_name(enum scn_kind k);

/*
 * The control-socket request (rtloop's protocol, README "Control socket")
 * that plays event e on the live rig, in SI units, into buf: returns 1, or
 * 0 for events that are not requests (phase, end), or -1 when buf is too
 * small.
 */
int scn_request(const struct scn_event *e, char *buf, size_t n);

#endif
