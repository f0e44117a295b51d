/*
 * drive_emu.h - an emulated CiA 402 servo drive, the CANopen slave side, pure
 * (frames in, frames out through a callback, no I/O, no clock of its own):
 * rigsim plays the top drive with it on the CAN bus, and servod's tests run
 * against it. The motor itself is the caller's: drive_emu_speed_cmd() says
 * what speed the drive's loop asks of it, drive_emu_tick() is told the
 * speed it has.
 *
 * What it implements (the objects servod uses):
 *   NMT          boot-up heartbeat at init, start / stop / pre-operational /
 *                reset node / reset communication commands (to this node or
 *                to all, node 0)
 *   heartbeat    producer at 0x1017 (ms, 0 = off), default params.heartbeat_ms
 *   SDO server   expedited upload and download of:
 *                  0x1000 device type (ro), 0x1001 error register (ro),
 *                  0x1017 producer heartbeat time (u16),
 *                  0x1400.1 / 0x1800.1 RPDO1 / TPDO1 COB-ID (u32, bit 31 =
 *                    not valid), 0x1800.2 transmission type (u8), 0x1800.5
 *                    event timer (u16, ms),
 *                  0x1600 / 0x1A00 RPDO1 / TPDO1 mapping (sub 0 = count,
 *                    subs 1..8 = 0xIIIISSBB), writable only while the PDO is
 *                    not valid and its count is 0 (else abort 0x08000022,
 *                    state), entries limited to the objects below (else
 *                    0x06040041, cannot be mapped),
 *                  0x603F error code (ro), 0x6040 controlword (u16), 0x6041
 *                    statusword (ro), 0x6060 modes of operation (i8: 3 only,
 *                    else abort 0x06090030), 0x6061 display (ro), 0x606C
 *                    velocity actual (ro, i32), 0x60FF target velocity (i32),
 *                    0x6083 / 0x6084 profile acceleration / deceleration
 *                    (u32, velocity units per s);
 *                anything else: abort 0x06020000 (no object) or 0x06090011
 *                (no sub-index); a write of a read-only object 0x06010002;
 *                a length mismatch 0x06070010; segmented transfers 0x05040001
 *   RPDO1        received only in NMT operational and while valid: the
 *                mapped objects are written (default mapping: controlword,
 *                target velocity)
 *   TPDO1        sent every event timer ms in NMT operational while valid
 *                (default mapping: statusword, velocity actual)
 *   402          the controlword drives cia402_apply(); in FAULT a rising
 *                edge of bit 7 resets (error code cleared, EMCY 0x0000 sent)
 *   EMCY         on drive_emu_fault() (code, error register bit 0) and on
 *                the reset
 *
 * Speed: in OPERATION_ENABLED, profile velocity mode, NMT operational, the
 * drive ramps its demand toward target velocity * vel_lsb_rad_s at the
 * profile acceleration/deceleration (if set, else at once); in QUICK_STOP
 * and every other state the demand is 0 (the motor stops).
 *
 * Invariants: no allocation, bounded work per call; every frame it does
 * not answer is counted in one of its counters; the defaults after init and
 * after an NMT reset node are the same.
 */
#ifndef RTRIG_DRIVERS_SERVO_DRIVE_EMU_H
#define RTRIG_DRIVERS_SERVO_DRIVE_EMU_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

#include "drivers/servo/canopen.h"
#include "drivers/servo/cia402.h"

typedef void (*drive_emu_send_fn)(void *arg, const struct can_frame *f);

struct drive_emu_params {
	unsigned node;           /* 1..127 */
	double vel_lsb_rad_s;    /* SI value of one velocity unit */
	uint16_t heartbeat_ms;   /* 0x1017 after a reset */
	uint16_t tpdo_ms;        /* 0x1800.5 after a reset */
};

struct drive_emu_counts {
	uint64_t sdo_requests, sdo_aborts;
	uint64_t rpdos;          /* RPDO1 frames applied */
	uint64_t rpdos_ignored;  /* RPDO1 outside operational or while not valid */
	uint64_t nmt_commands;
	uint64_t heartbeats, tpdos, emcys;
	uint64_t ignored;        /* frames for other nodes or functions */
	uint64_t fault_resets;
	uint64_t master_heartbeats; /* the consumed master's heartbeats (0x1016.1) */
	uint64_t master_losses;     /* heartbeat events: the master silent past its time */
};

struct drive_emu {
	struct drive_emu_params p;
	drive_emu_send_fn send;
	void *arg;
	/* communication */
	enum co_nmt_state nmt;
	uint16_t heartbeat_ms;
	uint32_t rpdo_cob, tpdo_cob; /* bit 31: not valid */
	uint8_t tpdo_type;
	uint16_t tpdo_ms;
	struct co_pdo_map rpdo_map, tpdo_map;
	int64_t next_heartbeat_ns, next_tpdo_ns;
	uint32_t hb_consumer;        /* 0x1016.1: master node << 16 | time ms (0: off) */
	int64_t master_hb_ns;        /* the master's last heartbeat (0: not monitoring) */
	bool silent;                 /* fault hook: no heartbeat, no TPDO */
	/* the drive */
	enum cia402_state state;
	uint16_t controlword, last_cw;
	int8_t mode;
	int32_t target_vel;          /* 0x60FF, units */
	int32_t vel_actual;          /* 0x606C, units */
	uint32_t profile_accel, profile_decel; /* units / s; 0: no ramp */
	uint16_t error_code;         /* 0x603F */
	uint8_t error_reg;           /* 0x1001 */
	int16_t abort_option;        /* 0x6007: reaction to the master's loss (0..3) */
	double demand_rad_s;         /* what the drive asks of its motor */
	int64_t last_tick_ns;
	struct drive_emu_counts n;
};

/* Resets everything to the defaults and sends the boot-up heartbeat. */
void drive_emu_init(struct drive_emu *d, const struct drive_emu_params *p, drive_emu_send_fn send,
		    void *arg, int64_t now_ns);

/* One frame from the bus (any identifier; the drive takes what is its). */
void drive_emu_rx(struct drive_emu *d, const struct can_frame *f, int64_t now_ns);

/* Time passes: the demand ramps; heartbeat and TPDO1 go out when due;
 * omega_rad_s is the motor's speed now (velocity actual). */
void drive_emu_tick(struct drive_emu *d, int64_t now_ns, double omega_rad_s);

/* The speed the drive's loop asks of the motor, rad/s. */
double drive_emu_speed_cmd(const struct drive_emu *d);

/* Fault hook: the drive goes to FAULT with this error code (EMCY sent). */
void drive_emu_fault(struct drive_emu *d, uint16_t code, int64_t now_ns);

/* Fault hook: the drive stops sending heartbeats and TPDOs (or starts again). */
void drive_emu_set_silent(struct drive_emu *d, bool silent);

#endif
