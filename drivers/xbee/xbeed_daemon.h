/*
 * xbeed_daemon.h - the xbeed process once its configuration is accepted:
 * the down-hole sensor's serial port in, the `xbee` bus channel out.
 *
 * Order of things in xbeed_daemon_run():
 *   1. SIGTERM and SIGINT blocked and read through a signalfd.
 *   2. Memory locked (rt_proc_setup); a refusal is a warning, or exit 2
 *      with xbeed.refuse_degraded.
 *   3. The `xbee` channel's writer opened (capacity xbeed.capacity, group
 *      bus.group).
 *   4. The serial port opened through serial_link (a missing device is
 *      retried with back-off, not an error).
 *   5. READY=1 (STATUS says whether the device is there yet), then the I/O
 *      loop: serial_link_run for at most xbeed.heartbeat_s per turn; every
 *      sample published with its receive time; NO_DATA once after
 *      xbeed.no_data_s without a sample; DEVICE_LOST when the port goes
 *      away; the heartbeat refreshed every turn; the watchdog fed with the
 *      turn count; every state change printed once on stderr and sent as
 *      STATUS.
 *   6. On SIGTERM/SIGINT: STOPPING=1, the port and the writer closed (the
 *      segment stays for its readers), exit 0.
 *
 * Exit status: 0 stopped by a signal; 1 a runtime failure (the channel
 * cannot be opened, io_uring fails); 2 refusing to run degraded.
 */
#ifndef RTRIG_DRIVERS_XBEE_XBEED_DAEMON_H
#define RTRIG_DRIVERS_XBEE_XBEED_DAEMON_H

#include <sys/types.h>

#include "drivers/xbee/xbeed_schema.h"

struct xbeed_opts {
	const struct xbeed_params *p;
	const char *instance; /* bus instance (bus.instance) */
	gid_t bus_gid;        /* group of the segment; (gid_t)-1: ours */
};

/* Runs until a stop signal; returns the exit status. */
int xbeed_daemon_run(const struct xbeed_opts *o);

#endif
