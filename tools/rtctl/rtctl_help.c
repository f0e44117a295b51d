/*
 * rtctl_help.c - usage texts (see rtctl_help.h).
 */
#include <stdarg.h>
#include <string.h>

#include "rtloop/rt_cli.h"
#include "tools/rtctl/rtctl.h"
#include "tools/rtctl/rtctl_help.h"

static const char overview[] =
	"usage: rtctl [-c FILE] [--instance NAME] [--socket PATH] VERB [ARGS...]\n"
	"\n"
	"The rig's operator tool: reads the bus (read-only) for status and recordings,\n"
	"talks to rtloop's control socket for everything that changes the rig.\n"
	"\n"
	"  -c FILE          the rig configuration (default " RTCTL_DEFAULT_CONFIG " when it\n"
	"                   exists, else the built-in defaults): bus.instance,\n"
	"                   rtloop.socket_path, the channels' staleness windows\n"
	"  --instance NAME  bus instance (overrides bus.instance)\n"
	"  --socket PATH    rtloop's control socket (overrides rtloop.socket_path)\n"
	"\n"
	"verbs:\n"
	"  status [--watch [S]] [--json]    every process, latest values, mode, safety\n"
	"  mode MODE [KEY=VALUE ...]        set points, then the mode\n"
	"  set KEY=VALUE ...                set points and live parameters\n"
	"  get [SECTION.KEY]                live parameters\n"
	"  estop | reset                    trip now; clear a latched trip\n"
	"  tare                             the load cell's zero (rig at rest)\n"
	"  latency                          rtloop's wake-up latency histogram\n"
	"  record FILE.csv [--duration S] [--channels LIST] [--priority P]\n"
	"  sweep [--out PLATEAUS.csv]       the identification sweep's plateau table\n"
	"  run SCENARIO.scn [--record FILE.csv]\n"
	"\n"
	"`rtctl VERB --help` for each. Exit status: 0 ok, 1 the rig refused or failed\n"
	"(or rtloop cannot be reached), 2 usage or configuration error.\n";

struct verb_help {
	const char *verb, *text;
};

static const struct verb_help helps[] = {
	{ "status",
	  "usage: rtctl status [--watch [SECONDS]] [--count N] [--json]\n"
	  "\n"
	  "Every channel's writer (xbee, servo, loadcell, stepper, cmd, ctl, and truth when\n"
	  "rigsim runs): alive, stale (heartbeat older than its window) or dead (writer\n"
	  "gone), heartbeat age, epoch, pid; the latest omega1, omega2, WOB, TOB, feed and\n"
	  "position; rtloop's mode, safety state and trip cause, loop latency and SSS.\n"
	  "Read from the bus only: works while rtloop is down.\n"
	  "\n"
	  "  --watch [S]   refresh every S seconds (default 1) until interrupted: in place\n"
	  "                on a terminal, as successive blocks otherwise\n"
	  "  --count N     with --watch: stop after N refreshes\n"
	  "  --json        one JSON object (with --watch: one object per line)\n" },
	{ "mode",
	  "usage: rtctl mode idle|open-loop|wob|feedback|sweep [KEY=VALUE ...]\n"
	  "\n"
	  "Sends the KEY=VALUE set points and parameters first (as `rtctl set`), then the\n"
	  "mode request; prints rtloop's replies. Exit 1 when rtloop refuses either.\n" },
	{ "set",
	  "usage: rtctl set KEY=VALUE ...\n"
	  "\n"
	  "Set points top_rpm, top_rad_s, wob_n, feed_mm_s, feed_m_s, and live parameters\n"
	  "SECTION.KEY of [control] [telemetry] [safety] [rig] (up to 8 per line). rtloop\n"
	  "checks every value first; a refused line changes nothing (exit 1, the reason).\n" },
	{ "get",
	  "usage: rtctl get [SECTION.KEY]\n"
	  "\n"
	  "Every live parameter, one per line, or the one named.\n" },
	{ "estop",
	  "usage: rtctl estop\n"
	  "\n"
	  "Trips the rig now: the feed stops, the bit backs off, rotation stops; latched\n"
	  "until `rtctl reset`.\n" },
	{ "reset",
	  "usage: rtctl reset\n"
	  "\n"
	  "Clears a latched trip. Refused while the trip sequence runs or its cause\n"
	  "persists (exit 1 with the cause).\n" },
	{ "tare",
	  "usage: rtctl tare\n"
	  "\n"
	  "Asks loadcelld for a tare (through rtloop's cmd channel): it averages its next\n"
	  "samples and takes them as the zero, or rejects a noisy tare. Only with the rig\n"
	  "at rest (mode idle; else exit 1 with the reason).\n" },
	{ "latency",
	  "usage: rtctl latency\n"
	  "\n"
	  "rtloop's control-cycle wake-up latency since it started: the summary (min,\n"
	  "mean, p50, p99, p99.9, max, overruns, compute time) and a histogram table.\n" },
	{ "record",
	  "usage: rtctl record FILE.csv [--duration S] [--channels xbee,servo,...]\n"
	  "                    [--priority P]\n"
	  "\n"
	  "Records every record of the chosen channels (default: every channel present)\n"
	  "from now on, merged on the monotonic time base into one CSV: a row per record,\n"
	  "columns t_s (seconds from the start), channel, seq, epoch, then every field of\n"
	  "every channel as CHANNEL.FIELD (SI unit suffixes); a row fills its own\n"
	  "channel's columns and leaves the others empty. Records lost to lapping,\n"
	  "heartbeat gaps, deaths and restarts are reported on stderr and as `#` comment\n"
	  "lines in place; the counts per channel end the file. Until --duration S, or\n"
	  "until interrupted (Ctrl-C ends the file cleanly).\n"
	  "  --priority P  record at SCHED_FIFO priority P (1..99; root or RLIMIT_RTPRIO),\n"
	  "                below the rig's real-time threads (rtloop 80): a busy machine\n"
	  "                then cannot hold the recorder off for longer than the rings\n"
	  "                hold (bus.ring_s; at 10 kHz it needs a fifth of a core)\n" },
	{ "sweep",
	  "usage: rtctl sweep [--out PLATEAUS.csv] [--timeout S] [--record FILE.csv]\n"
	  "\n"
	  "Runs rtloop's identification sweep (`mode sweep`, the staircase of rtloop's\n"
	  "live control.sweep_* parameters), waits for it to end and writes the plateau\n"
	  "table rigfit reads (the columns of `rigsim --offline --plateaus`; stdout\n"
	  "without --out). Each plateau's statistics are taken from the bus over its\n"
	  "recording time (the last control.sweep_record_s before the controller moved\n"
	  "on). Exit 1 when the sweep is refused, aborted or late (after `mode idle`).\n"
	  "  --timeout S   give up after S seconds (default: twice the staircase's\n"
	  "                settling and recording time, plus 120 s)\n" },
	{ "run",
	  "usage: rtctl run SCENARIO.scn [--record FILE.csv]\n"
	  "\n"
	  "Plays a scenario file (README \"Scenario files\") on the live rig: each event\n"
	  "is sent to rtloop at its time; every request and reply is printed with its\n"
	  "time. A refused event, or Ctrl-C, stops the run: `mode idle`, exit 1. At the\n"
	  "end the rig stays in the mode the scenario left it in, unless --idle-at-end.\n"
	  "  --record FILE.csv  records every channel meanwhile (as `rtctl record`)\n"
	  "  --idle-at-end      send `mode idle` after the end event\n" },
};

const char *rtctl_help_text(const char *verb)
{
	if (!verb)
		return overview;
	for (size_t i = 0; i < sizeof helps / sizeof helps[0]; i++)
		if (strcmp(helps[i].verb, verb) == 0)
			return helps[i].text;
	return NULL;
}

int rtctl_usage_error(const char *verb, const char *fmt, ...)
{
	static char msg[2048];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	char prog[64];
	snprintf(prog, sizeof prog, "rtctl %s", verb);
	rt_cli_printf(prog, "%s (rtctl %s --help)", msg, verb);
	return RTCTL_USAGE;
}
