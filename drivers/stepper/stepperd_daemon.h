/*
 * stepperd_daemon.h - the stepper driver process's lifecycle, in order:
 *   1. SIGTERM/SIGINT blocked and read through a signalfd;
 *   2. real-time set-up (rt_proc_setup: locked memory, cpu_dma_latency);
 *      stepperd.refuse_degraded turns a missing privilege into exit 2;
 *   3. the GPIO port: hw through libgpiod, or virtual, waiting up to
 *      stepperd.attach_timeout_s for rigsim's gpio-in channel (one message
 *      naming rigsim); every output deasserted at once;
 *   4. the stepper channel's writer, before anything waits for cmd (rtloop
 *      waits for stepper before it creates cmd);
 *   5. the pulse thread (rt_thread: tick_s, priority, cpu); READY=1 once it
 *      has cycled; its first record is published, then ENABLE asserts;
 *   6. the main loop (every ~10 ms): opens the cmd readers until rtloop's
 *      channel exists and hands one to the pulse thread, checks the cmd
 *      writer's lock (a dead writer counts as stale), reports port errors,
 *      feeds the watchdog from the pulse thread's cycle count;
 *   7. on SIGTERM/SIGINT: command 0, wait (bounded by v_max / a_max + 1 s)
 *      for the generator to stop, stop the thread, deassert ENABLE, publish
 *      the last record (state STOPPED), close. A second signal skips the
 *      wait (ENABLE is deasserted all the same).
 *
 * Exit status: 0 stopped cleanly (also by a signal while it still waited
 * for rigsim's chip: nothing was started); 1 a runtime failure (no GPIO
 * chip, no rigsim within attach_timeout_s, bus error, the generator not
 * stopped in time); 2 refused to run degraded.
 */
#ifndef RTRIG_DRIVERS_STEPPER_STEPPERD_DAEMON_H
#define RTRIG_DRIVERS_STEPPER_STEPPERD_DAEMON_H

#include "drivers/stepper/stepperd_config.h"

int stepperd_daemon_run(const struct stepperd_config *cfg);

#endif
