/*
 * servod_master.h - servod's CANopen master for one CiA 402 drive in
 * profile velocity mode, pure: frames in (servod_master_rx), one call per
 * period (servod_master_period) that sends what is due and fills the servo
 * record, frames out and log lines through callbacks, the caller's clock.
 * The daemon (servod_daemon.c) wires it to can_port, the bus and systemd;
 * the tests wire it to drive_emu directly.
 *
 * Phases:
 *   WAIT_BOOT  wait for the drive's boot-up or any heartbeat of the node;
 *              none within heartbeat_timeout (at least 1 s): NMT reset node,
 *              again every such wait. A heartbeat not in pre-operational
 *              is answered with NMT enter pre-operational (PDOs stop while
 *              they are remapped).
 *   CONFIG     the SDO list of servod_boot.h, one transfer at a time with
 *              sdo_timeout and sdo_retries; an abort (code and text) or a
 *              timeout is logged and the start-up begins again after 1 s
 *              (BACKOFF); then NMT start.
 *   RUN        every period RPDO1 = (controlword, target velocity): the
 *              controlword from cia402_next toward OPERATION_ENABLED (the
 *              402 state from TPDO1's statusword), the target velocity the
 *              ramped command in vel_lsb units, rounded. The ramp follows
 *              the fresh command at ramp_rad_s2; with the command stale, the
 *              heartbeat lost or the bus off it goes to 0 at
 *              stale_ramp_rad_s2 on servod's own authority; while the drive
 *              is not operation enabled it is 0. In FAULT: disable voltage,
 *              then after fault_reset_s a fault reset (rising edge of bit 7,
 *              held until the fault clears or another fault_reset_s passes),
 *              at most fault_resets_max times per servod run, then it stays
 *              in fault (flagged, logged: a fault that keeps coming back
 *              needs a person). A heartbeat in boot-up (the drive rebooted)
 *              re-runs the start-up; one in pre-operational or stopped is
 *              answered with NMT start (except within 20 ms of the last
 *              NMT start: it was sent before the drive had it).
 *   STOPPING   (servod_master_stop) the command ramps to 0 at
 *              stale_ramp_rad_s2; at rest (|omega1| <= SERVOD_REST_RAD_S) the
 *              shutdown controlword until the drive shows ready to switch on
 *              (at most 0.5 s), then NMT enter pre-operational; bounded by
 *              |command| / stale_ramp_rad_s2 + 1 s, after which a quick stop
 *              is sent instead and the stop counts as late.
 *   DONE       nothing more is sent.
 *
 * Choice at the stop: NMT pre-operational rather than stopped: the PDOs
 * end (nobody drives the RPDO any more), the drive stays disabled, its
 * heartbeat goes on and its SDO server stays reachable, so the next servod
 * (or a technician's tool) finds it configured and answering without an
 * NMT reset; "stopped" would also shut the SDO server.
 *
 * Heartbeat consumer: no heartbeat for heartbeat_timeout in RUN or
 * STOPPING is HEARTBEAT_LOST (a safety event, logged once); a heartbeat
 * ends it. Error frames: bus-off or error-passive set BUS_OFF (logged); it
 * clears on a restarted / error-active frame, or on a heartbeat received
 * more than heartbeat_timeout after the last such frame. Frames that are
 * not the drive's (heartbeat, EMCY, SDO response, TPDO1 of the node) nor
 * error frames are counted in `ignored` and logged at 1, 2, 4, 8, ...
 *
 * Invariants: no allocation, no system call; every received frame lands in
 * exactly one counter (heartbeats, emcys, tpdos, sdo_frames, error_frames,
 * ignored); a log line is written on transitions only, never per period;
 * the controlword's bit 7 rises at most once per fault reset attempt.
 */
#ifndef RTRIG_DRIVERS_SERVO_SERVOD_MASTER_H
#define RTRIG_DRIVERS_SERVO_SERVOD_MASTER_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

#include "drivers/servo/cia402.h"
#include "drivers/servo/servod_boot.h"
#include "drivers/servo/servod_schema.h"
#include "drivers/servo/servod_sdo.h"
#include "shm/channels.h"

#define SERVOD_NMT_UNKNOWN 0xFF   /* nmt_state before any heartbeat */
#define SERVOD_REST_RAD_S 0.05    /* |omega1| at or below: at rest for the stop */
#define SERVOD_LOG_MAX 256

typedef void (*servod_send_fn)(void *arg, const struct can_frame *f);
typedef void (*servod_log_fn)(void *arg, const char *line);

struct servod_master_cfg {
	unsigned node;
	double vel_lsb_rad_s;
	double ramp_rad_s2, stale_ramp_rad_s2;
	uint16_t heartbeat_ms, tpdo_ms;
	unsigned master_node;
	int64_t master_heartbeat_ns;  /* servod's own heartbeat period (0: none) */
	uint16_t drive_consumer_ms;   /* the drive's watch of it (0x1016.1) */
	int64_t heartbeat_timeout_ns;
	int64_t sdo_timeout_ns;
	int sdo_retries;
	int64_t fault_reset_ns;
	int fault_resets_max;
};

enum servod_phase { SERVOD_WAIT_BOOT, SERVOD_CONFIG, SERVOD_BACKOFF, SERVOD_RUN, SERVOD_STOPPING,
		    SERVOD_DONE };

struct servod_master_counts {
	uint64_t heartbeats, emcys, tpdos, sdo_frames, error_frames, ignored;
	uint64_t sdo_aborts;     /* transfers ended by an abort (the drive's or our timeout's) */
	uint64_t rpdos, nmt_sent, startups, fault_resets;
	uint64_t heartbeats_sent; /* servod's own (master_heartbeat_ms) */
};

struct servod_master {
	struct servod_master_cfg c;
	servod_send_fn send;
	servod_log_fn log;
	void *arg;
	enum servod_phase phase;
	int64_t wait_ns;               /* WAIT_BOOT / BACKOFF: act at this time */
	bool reset_said;
	struct servod_sdo sdo;
	struct servod_boot_step boot[SERVOD_BOOT_MAX];
	size_t nboot, boot_at;
	/* the drive as seen */
	uint8_t nmt;                   /* the state in the drive's last heartbeat, or SERVOD_NMT_UNKNOWN */
	int64_t last_hb_ns;
	bool hb_lost;
	uint16_t statusword;
	enum cia402_state state;
	int32_t vel_actual;
	int64_t last_tpdo_ns;          /* 0: none yet */
	uint16_t error_code;
	/* what servod sends */
	uint16_t cw;
	double out_rad_s;
	/* fault handling */
	int64_t fault_t0_ns;
	int fault_attempts;
	bool gave_up_said;
	/* bus */
	bool bus_off;
	int64_t bus_err_ns;
	uint64_t ignored_said;
	/* stop */
	bool stop_req, stop_late;
	int64_t stop_deadline_ns, shutdown_ns;
	bool enabled_once;             /* reached OPERATION_ENABLED at least once */
	int64_t last_period_ns;        /* 0: no period yet */
	int64_t next_own_hb_ns;        /* servod's own heartbeat due (0: none sent yet) */
	int64_t start_ns;              /* the last NMT start sent */
	struct servod_master_counts n;
};

/* The master's parameters from [servod]. */
void servod_master_cfg_from(struct servod_master_cfg *c, const struct servod_params *p);

void servod_master_init(struct servod_master *m, const struct servod_master_cfg *c,
			servod_send_fn send, servod_log_fn log, void *arg, int64_t now_ns);
void servod_master_rx(struct servod_master *m, const struct can_frame *f, int64_t now_ns);
/* One period. cmd_fresh: a fresh command of cmd_rad_s (else stale / none /
 * writer dead). Fills rec (t_ns = now_ns; seq and epoch left to the bus). */
void servod_master_period(struct servod_master *m, int64_t now_ns, bool cmd_fresh,
			  double cmd_rad_s, struct ch_servo_rec *rec);
/* Begins the stop (idempotent). */
void servod_master_stop(struct servod_master *m, int64_t now_ns);
/* True once the stop is over (DONE). */
bool servod_master_done(const struct servod_master *m);
const char *servod_phase_name(enum servod_phase p);

#endif
