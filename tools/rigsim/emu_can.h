/*
 * emu_can.h - the emulated rig's CAN bus and its two devices: rigsim hosts
 * the CAN hub (drivers/can/can_hub.h) on its own thread when
 * emulator.can_hub is set, and plays, as one client of it (or of
 * servod.interface, a real or vcan bus, when it is not):
 *   - the top drive: a CiA 402 drive (drivers/servo/drive_emu.h) whose
 *     speed demand is the model's top-drive command and whose velocity
 *     actual is the model's servo sensor sample ([servod] node,
 *     vel_lsb_rad_s, heartbeat_ms, tpdo_ms are its start-up values);
 *   - the load cell: one frame in the [loadcelld] layout per load-cell
 *     sample of the model (lc_encode);
 * and the CAN faults of the test hook, at model times from the start:
 * drive fault (EMCY), a silent drive (no heartbeat, no TPDO) for a while,
 * a bus-off error frame (only on the hub: SocketCAN does not let a node send
 * error frames), garbage frames at a rate, a frozen load cell.
 *
 * Invariants: emu_can_rx() and emu_can_tick() run on the model's real-time
 * thread: no allocation; their system calls are the port's non-blocking
 * recvmsg/send (the emulated devices' wire). The hub's thread (SCHED_FIFO
 * just below the model's, as the bus has no software latency on a real
 * rig) never touches the devices.
 */
#ifndef RTRIG_RIGSIM_EMU_CAN_H
#define RTRIG_RIGSIM_EMU_CAN_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "drivers/can/can_hub.h"
#include "drivers/can/can_port.h"
#include "drivers/loadcell/lc_frame.h"
#include "drivers/servo/drive_emu.h"
#include "tools/rigsim/offline.h"
#include "tools/rigsim/plant.h"
#include "tools/rigsim/prng.h"

#define EMU_CAN_ERR_MAX 512

struct emu_can_counts {
	uint64_t rx, tx, tx_failed;
	uint64_t lc_frames, garbage, bus_off;
	int last_tx_errno;
};

struct emu_can {
	bool drive_on, lc_on;
	bool hub_on;
	struct can_hub hub;
	pthread_t hub_thread;
	atomic_bool hub_stop;
	bool hub_started;
	int hub_priority;            /* SCHED_FIFO, just below the model's thread */
	struct can_port port;
	bool port_open;
	struct drive_emu drive;
	struct lc_layout lc;
	struct can_frame lc_last;
	bool lc_have_last;
	struct prng g;
	/* faults: model times (ns from start; 0: never) and their state */
	int64_t t0_ns;
	int64_t drive_fault_ns, silent_from_ns, silent_until_ns, bus_off_ns, freeze_ns;
	uint16_t drive_fault_code;
	bool drive_fault_done, bus_off_done, silent;
	double garbage_per_ns, garbage_credit;
	int64_t garbage_last_ns;     /* the tick that last added garbage credit */
	struct emu_can_counts n;
};

/* Starts the hub (if configured) and opens the port; nothing when neither
 * device is on the CAN bus. 0, or -1 with err. */
int emu_can_open(struct emu_can *c, const struct offline_config *cfg, int64_t now_ns,
		 char err[EMU_CAN_ERR_MAX]);

/* Real-time thread: every frame waiting goes to the drive. */
void emu_can_rx(struct emu_can *c, int64_t now_ns);

/* Real-time thread: the drive's speed demand for the model, rad/s. */
double emu_can_speed_cmd(const struct emu_can *c);

/* Real-time thread, after the model's step: the drive's heartbeat and TPDO,
 * the load cell's fresh sample, the faults due. */
void emu_can_tick(struct emu_can *c, int64_t now_ns, const struct plant_output *out);

void emu_can_close(struct emu_can *c);

#endif
