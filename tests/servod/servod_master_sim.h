/*
 * servod_master_sim.h - what the servod master tests (test_servod_master,
 * test_servod_master_faults) share: servod's master logic and the emulated
 * drive in one process on a simulated 1 ms clock, no I/O. Frames go through
 * two queues delivered until both are empty (an instant bus); the motor is
 * ideal (its speed is the drive's demand) unless motor_stuck. The frames
 * the master sends are tallied (controlwords, bit 7 edges, NMT commands,
 * SDO requests by index, client aborts) and its log kept in log[].
 * Knobs: connected (the drive hears the bus), drop_sdo (its SDO answers
 * lost), abort_mode_left (answers to 0x6060 replaced by a range abort).
 *
 * Invariants: sim_start() clears the whole struct sim and starts the master
 * at t = 1 s with mcfg (node 1, ramps 50 and 10 rad/s^2, heartbeat 100 ms,
 * timeout 350 ms, SDO 100 ms x 3, fault resets at 0.5 s at most 2); every
 * waiting helper is bounded in simulated milliseconds; a queue overflowing
 * (Q frames) fails the test.
 */
#ifndef RTRIG_TESTS_SERVOD_SERVOD_MASTER_SIM_H
#define RTRIG_TESTS_SERVOD_SERVOD_MASTER_SIM_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <linux/can.h>

#include "drivers/servo/drive_emu.h"
#include "drivers/servo/servod_master.h"
#include "shm/channels.h"

#define MS 1000000LL
#define NODE 1
#define Q 256
#define LSB 0.01

struct sim {
	struct servod_master m;
	struct drive_emu d;
	struct can_frame to_drive[Q], to_master[Q];
	size_t nd, nm;
	int64_t now;
	bool connected;       /* the drive is on the bus */
	bool drop_sdo;        /* the drive's SDO answers are lost */
	int abort_mode_left;  /* answers to 0x6060 replaced by an abort */
	bool motor_stuck;     /* the motor keeps its speed whatever the demand */
	double omega;
	bool fresh;
	double cmd;
	struct ch_servo_rec rec;
	uint16_t last_cw;
	uint64_t cw_rises;    /* rising edges of controlword bit 7 in RPDOs */
	uint16_t cws[32];     /* distinct controlwords in order */
	size_t ncws;
	uint64_t nmt_cmds[256];
	uint64_t sdo_req_by_index[0x10000 / 256]; /* requests by index >> 8 */
	uint64_t sdo_client_aborts;
	char log[1 << 16];
	size_t nlog;
};

/* The one simulation every case uses (sim_start() resets it). */
extern struct sim S;

/* The drive powers up (again): its defaults, its boot-up sent. */
void drive_boot(struct sim *s);
/* Delivers queued frames, both ways, until none is left. */
void deliver(struct sim *s);
/* A fresh master at t = 1 s, with the drive booted if with_drive. */
void sim_start(struct sim *s, bool with_drive);
/* One 1 ms period: the drive's tick, the motor, the master's period. */
void step(struct sim *s);
void run_ms(struct sim *s, int ms);
/* Steps until flags & mask == want; the milliseconds it took, or -1. */
int until_flags(struct sim *s, uint32_t mask, uint32_t want, int max_ms);
int until_enabled(struct sim *s, int max_ms);
/* Started and the drive operation enabled (within 1 s). */
void sim_enabled(struct sim *s);
/* Enabled, then ms of a fresh command of 10 rad/s. */
void sim_turning(struct sim *s, int ms);

#endif
