/*
 * servod_daemon.h - the servod process's lifecycle, in order:
 *   1. SIGTERM/SIGINT through a signalfd (rt_sig), SIGPIPE ignored;
 *   2. memory locked (rt_proc_setup; cpu_dma_latency dropped: servod waits on
 *      I/O and a timer, not on a real-time period); servod.refuse_degraded
 *      turns unlocked memory into exit 2;
 *   3. the servo channel's writer (before cmd: rtloop waits for servo);
 *   4. the CAN port (servod.interface; no filter, so frames that are not
 *      the drive's reach the master and are counted there), opened and,
 *      when it fails or goes away (the hub stopped, the adapter gone),
 *      reopened with back-off while servod keeps running: the master's
 *      heartbeat consumer flags the silence and the drive's next heartbeat
 *      decides what follows (nothing, NMT start, or the whole start-up);
 *   5. one io_uring loop: the CAN receive (drained without waiting after
 *      each completion), a timerfd at servod.period_s, the signalfd;
 *      each timer expiry is one period of servod_master: the cmd channel
 *      judged (no record, heartbeat older than servod.cmd_stale_s, writer
 *      dead or segment replaced: stale), RPDO1 sent, the servo record
 *      published (which refreshes its heartbeat); READY=1 the first time
 *      the drive is operation enabled, STATUS with every log line until
 *      then, WATCHDOG=1 while periods advance;
 *   6. on SIGTERM/SIGINT the master's stop (ramp to 0, shutdown, NMT
 *      pre-operational, bounded); a second signal leaves at once.
 *
 * Exit status: 0 stopped (the drive at rest and disabled, or never
 * enabled); 1 a runtime failure (bus, timer, io_uring, a SocketCAN
 * interface on a kernel without CAN sockets), the stop not at rest in
 * time, or a second signal; 2 refused to run degraded.
 */
#ifndef RTRIG_DRIVERS_SERVO_SERVOD_DAEMON_H
#define RTRIG_DRIVERS_SERVO_SERVOD_DAEMON_H

#include <sys/types.h>

#include "drivers/servo/servod_schema.h"

struct servod_opts {
	const struct servod_params *p;
	const char *instance; /* bus.instance */
	gid_t bus_gid;        /* (gid_t)-1: leave as created */
};

int servod_daemon_run(const struct servod_opts *o);

#endif
