/*
 * rtloop_schema.c - the [rtloop] and [bus] schema tables (see
 * rtloop_schema.h). Each row: section, key, type, field, range, default,
 * unit, one line of documentation.
 */
#include <stddef.h>

#include "rtloop/rtloop_schema.h"
#include "shm/bus.h"

#define R(field) offsetof(struct rtloop_params, field)
#define B(field) offsetof(struct rtl_bus_params, field)

#define RD(key_, off, def_, unit_, lo, hi, doc_)                                              \
	{ .section = "rtloop", .key = (key_), .type = CFG_DOUBLE, .offset = (off), .min = (lo), \
	  .max = (hi), .def = (def_), .unit = (unit_), .doc = (doc_) }
#define RI(key_, off, def_, unit_, lo, hi, doc_)                                              \
	{ .section = "rtloop", .key = (key_), .type = CFG_INT, .offset = (off), .min = (lo),    \
	  .max = (hi), .def = (def_), .unit = (unit_), .doc = (doc_) }

static const struct cfg_key rtloop_keys[] = {
	RI("priority", R(priority), "80", "", 1, 99, "SCHED_FIFO priority of the control thread"),
	RI("cpu", R(cpu), "-1", "", -1, 1023, "CPU the control thread is pinned to (-1: none)"),
	{ .section = "rtloop", .key = "refuse_degraded", .type = CFG_BOOL,
	  .offset = R(refuse_degraded), .def = "false", .unit = "",
	  .doc = "exit (status 2) instead of running without SCHED_FIFO or locked memory" },
	RI("stack_kib", R(stack_kib), "256", "KiB", 128, 65536,
	   "control thread stack, prefaulted before the first cycle"),
	RD("attach_timeout_s", R(attach_timeout_s), "10", "s", 0, 3600,
	   "wait this long for the device channels' writers at start"),
	RD("stale_margin_s", R(stale_margin_s), "0.01", "s", 0, 10,
	   "margin added to three nominal periods for the default staleness windows"),
	RD("xbee_period_s", R(period_s[CTL_CHAN_XBEE]), "0.01", "s", 1e-5, 10,
	   "nominal period of the down-hole sensor's records (100 Hz)"),
	RD("servo_period_s", R(period_s[CTL_CHAN_SERVO]), "0.001", "s", 1e-5, 10,
	   "nominal period of servod's records"),
	RD("loadcell_period_s", R(period_s[CTL_CHAN_LOADCELL]), "0.001", "s", 1e-5, 10,
	   "nominal period of loadcelld's records"),
	RD("stepper_period_s", R(period_s[CTL_CHAN_STEPPER]), "0.001", "s", 1e-5, 10,
	   "nominal period of stepperd's records"),
	RD("xbee_stale_s", R(stale_s[CTL_CHAN_XBEE]), "0", "s", 0, 60,
	   "xbee staleness window (heartbeat age); 0: 3 x xbee_period_s + stale_margin_s"),
	RD("servo_stale_s", R(stale_s[CTL_CHAN_SERVO]), "0", "s", 0, 60,
	   "servo staleness window; 0: 3 x servo_period_s + stale_margin_s"),
	RD("loadcell_stale_s", R(stale_s[CTL_CHAN_LOADCELL]), "0", "s", 0, 60,
	   "loadcell staleness window; 0: 3 x loadcell_period_s + stale_margin_s"),
	RD("stepper_stale_s", R(stale_s[CTL_CHAN_STEPPER]), "0", "s", 0, 60,
	   "stepper staleness window; 0: 3 x stepper_period_s + stale_margin_s"),
	RD("dead_check_s", R(dead_check_s), "0.02", "s", 0.001, 1,
	   "how often the writers' locks are checked for dead devices (non-real-time thread)"),
	RD("stop_timeout_s", R(stop_timeout_s), "10", "s", 0, 600,
	   "on SIGTERM/SIGINT: longest wait for feed 0 and the top drive at rest"),
	RD("request_timeout_s", R(request_timeout_s), "1", "s", 0.01, 60,
	   "longest wait of a control-socket request for the cycle's verdict"),
	{ .section = "rtloop", .key = "socket_path", .type = CFG_STRING, .offset = R(socket_path),
	  .min = 1, .def = "/run/rtrig/rtloop.sock", .unit = "", .str_size = RTL_PATH_MAX,
	  .doc = "control socket (Unix stream), absolute path" },
	{ .section = "rtloop", .key = "socket_group", .type = CFG_STRING,
	  .offset = R(socket_group), .min = 0, .def = "", .unit = "", .str_size = RTL_NAME_MAX,
	  .doc = "group (name or number) allowed on the control socket besides root; empty: "
		 "root only" },
	RI("socket_mode", R(socket_mode), "0660", "", 0, 0777,
	   "permission bits of the socket file (octal with a leading 0)"),
};

static const struct cfg_key bus_keys[] = {
	{ .section = "bus", .key = "instance", .type = CFG_STRING, .offset = B(instance),
	  .min = 1, .def = BUS_DEFAULT_INSTANCE, .unit = "", .str_size = RTL_NAME_MAX,
	  .doc = "bus instance: channels are /<instance>.<channel> (letters, digits, - and _)" },
	{ .section = "bus", .key = "group", .type = CFG_STRING, .offset = B(group), .min = 0,
	  .def = "", .unit = "", .str_size = RTL_NAME_MAX,
	  .doc = "group (name or number) of the segments rtloop writes (mode 0640); empty: the "
		 "process's own" },
	{ .section = "bus", .key = "cmd_capacity", .type = CFG_INT, .offset = B(cmd_capacity),
	  .min = 2, .max = 1 << 20, .def = "1024", .unit = "records",
	  .doc = "least slots of the cmd ring (power of two; more when bus.ring_s needs more)" },
	{ .section = "bus", .key = "ctl_capacity", .type = CFG_INT, .offset = B(ctl_capacity),
	  .min = 2, .max = 1 << 20, .def = "4096", .unit = "records",
	  .doc = "least slots of the ctl ring (power of two; more when bus.ring_s needs more)" },
	{ .section = "bus", .key = "ring_s", .type = CFG_DOUBLE, .offset = B(ring_s), .min = 0,
	  .max = 3600, .def = "4", .unit = "s",
	  .doc = "the cmd and ctl rings hold at least this long of records at control.period_s "
		 "(a recorder stalled this long loses nothing); 0: the capacities alone" },
};

struct cfg_schema rtl_rtloop_schema(struct rtloop_params *p)
{
	return (struct cfg_schema){ .keys = rtloop_keys,
				    .nkeys = sizeof rtloop_keys / sizeof rtloop_keys[0],
				    .target = p };
}

struct cfg_schema rtl_bus_schema(struct rtl_bus_params *p)
{
	return (struct cfg_schema){ .keys = bus_keys, .nkeys = sizeof bus_keys / sizeof bus_keys[0],
				    .target = p };
}

size_t rtl_sections_schemas(struct rtl_sections *s, struct cfg_schema out[RTL_SECTIONS_NSCHEMAS])
{
	out[0] = rtl_rtloop_schema(&s->rt);
	out[1] = rtl_bus_schema(&s->bus);
	return RTL_SECTIONS_NSCHEMAS;
}
