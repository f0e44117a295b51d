/*
 * loadcelld_daemon.h - the loadcelld process once its configuration is
 * accepted: the load cell's CAN frames in, the `loadcell` bus channel out.
 *
 * Order of things in loadcelld_daemon_run():
 *   1. SIGTERM, SIGINT (stop) and SIGUSR1 (tare request) blocked and read
 *      through a signalfd polled by the ring; SIGPIPE ignored.
 *   2. A kernel without CAN sockets and a SocketCAN interface configured:
 *      exit 1 with the fix (interface = hub:PATH for the emulated rig).
 *   3. Memory locked (rt_proc_setup); a refusal is a warning, or exit 2
 *      with loadcelld.refuse_degraded.
 *   4. The `loadcell` writer opened (capacity, bus.group) and one record
 *      published at once, flagged STALE with NaN values, so the previous
 *      run's last reading never looks fresh under our new heartbeat.
 *   5. The CAN port opened with a filter for the layout's COB-ID (error
 *      frames always pass); an open that fails (hub not there yet, no such
 *      interface) is reported once and retried with back-off, as is a port
 *      that goes away later (the hub stopped): loadcelld keeps running.
 *   6. The loop, one io_uring: each frame through loadcelld_core (one
 *      record per frame, h.t_ns its receive time), its events logged once
 *      each on stderr and as STATUS; the silence check, the cmd channel's
 *      tare_seq and the heartbeat every turn, a turn lasting at most
 *      loadcelld.period_s; WATCHDOG=1 while turns advance. STATUS until the
 *      first frame arrives, READY=1 then.
 *   7. SIGTERM/SIGINT: STOPPING=1, a summary line with every counter, the
 *      port and the writer closed (the segment stays for its readers),
 *      exit 0.
 *
 * Exit status: 0 stopped by a signal; 1 a runtime failure (channel, ring,
 * kernel without CAN); 2 refusing to run degraded.
 */
#ifndef RTRIG_DRIVERS_LOADCELL_LOADCELLD_DAEMON_H
#define RTRIG_DRIVERS_LOADCELL_LOADCELLD_DAEMON_H

#include <sys/types.h>

#include "drivers/loadcell/loadcelld_schema.h"

struct loadcelld_opts {
	const struct loadcelld_params *p;
	const char *instance; /* bus instance (bus.instance) */
	gid_t bus_gid;        /* group of the segment; (gid_t)-1: ours */
};

/* Runs until a stop signal; returns the exit status. */
int loadcelld_daemon_run(const struct loadcelld_opts *o);

#endif
