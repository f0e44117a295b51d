/*
 * rtloop_daemon.h - `rtloop -c FILE`: the controller process. Lifecycle:
 *
 *   1. (the caller loaded and validated the whole configuration)
 *   2. SIGTERM/SIGINT blocked and read through a signalfd (the control
 *      thread inherits the mask: signals never interrupt the cycle)
 *   3. real-time checks: SCHED_FIFO probed, memory locked, cpu_dma_latency
 *      held; with rtloop.refuse_degraded a missing guarantee exits 2
 *   4. device channels attached (waiting up to rtloop.attach_timeout_s),
 *      cmd and ctl created, controller and mailbox allocated and touched
 *   5. control socket opened; control thread started
 *   6. READY=1 once the first cycle ran; then the main loop: control socket,
 *      verdicts, writer-death checks, logs, watchdog
 *   7. SIGTERM/SIGINT: "mode idle" is posted (feed to 0, top drive ramped
 *      down), the loop waits for the rig at rest (rtloop.stop_timeout_s),
 *      the thread stops after publishing that state; everything is closed.
 *      A second signal skips the wait.
 *
 * Exit status: 0 clean stop (also by a signal while it still waited for
 * the device channels: nothing was started); 1 a runtime failure (channels
 * missing after attach_timeout_s, socket, bus, rest not reached); 2 refused
 * to run degraded.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_DAEMON_H
#define RTRIG_RTLOOP_RTLOOP_DAEMON_H

#include "rtloop/rtloop_config.h"

int rtl_daemon_run(struct rtl_config *cfg);

#endif
