/*
 * channels.h - the records of rtrig's bus channels (DESIGN §3): one struct
 * per channel, its type id and its channel name, defined once here for every
 * writer and reader.
 *
 * Invariants
 *  - Plain structs of explicit-width fields, no pointers, no padding holes:
 *    each member is placed at a multiple of its size and the size is a
 *    multiple of 8 (checked below), so a record means the same in every
 *    process and the bus can copy it word by word.
 *  - Every record begins with struct bus_rec_head (seq, t_ns, epoch).
 *  - SI units, unit suffixes in names. A value that is not available is NaN
 *    (doubles) or the documented sentinel (integers).
 *  - Any change to a record's fields bumps its version in the type id, so
 *    readers built against the old layout are refused.
 */
#ifndef RTRIG_SHM_CHANNELS_H
#define RTRIG_SHM_CHANNELS_H

#include <stdint.h>

#include "shm/bus.h"
#include "shm/bus_types.h"

#define CH_XBEE "xbee"
#define CH_SERVO "servo"
#define CH_LOADCELL "loadcell"
#define CH_STEPPER "stepper"
#define CH_CMD "cmd"
#define CH_CTL "ctl"
#define CH_TRUTH "truth"

#define CH_TYPE_XBEE BUS_TYPE(0x0001, 2) /* v2: frames_aborted, escape_errors */
#define CH_TYPE_SERVO BUS_TYPE(0x0002, 1)
#define CH_TYPE_LOADCELL BUS_TYPE(0x0003, 1)
#define CH_TYPE_STEPPER BUS_TYPE(0x0004, 1)
#define CH_TYPE_CMD BUS_TYPE(0x0005, 2) /* v2: tare_seq */
#define CH_TYPE_CTL BUS_TYPE(0x0006, 2) /* v2: wakeup_max_ns, rt_flags, requests */
#define CH_TYPE_TRUTH BUS_TYPE(0x0007, 4) /* v3: the CAN devices; v4: slipped_steps, xbee_merged */

#define CH_RSSI_NONE INT32_MIN

/* xbeed: one record per down-hole sample received. h.t_ns: receive time. */
struct ch_xbee_rec {
	struct bus_rec_head h;
	double omega2_rad_s;      /* bit speed */
	double domega2_rad_s2;    /* bit acceleration */
	double battery_v;         /* sensor battery */
	uint32_t sample_counter;  /* the sensor's own counter (wraps) */
	int32_t rssi_dbm;         /* of the frame, CH_RSSI_NONE if the frame has none */
	uint16_t sensor_status;   /* the sensor's status bits */
	uint8_t payload_version;  /* down-hole payload format version */
	uint8_t frame_type;       /* XBee API frame type it came in (0x90, 0x91, 0x80, 0x81) */
	uint32_t link_state;      /* enum: 0 up, 1 no data, 2 device lost (reopening) */
	/* parser counters since start */
	uint64_t frames_ok;
	uint64_t checksum_errors;
	uint64_t length_errors;
	uint64_t unknown_frames;
	uint64_t payload_errors;
	uint64_t bytes_discarded;   /* garbage skipped while resynchronising */
	uint64_t samples_missed;    /* gaps in sample_counter */
	uint64_t frames_aborted;    /* mode 2: a delimiter inside a frame (a truncated frame) */
	uint64_t escape_errors;     /* mode 2: an escape followed by a delimiter */
	uint64_t device_losses;     /* the serial device went away (reopened since) */
};
enum { CH_XBEE_LINK_UP = 0, CH_XBEE_LINK_NO_DATA = 1, CH_XBEE_LINK_DEVICE_LOST = 2 };

/* servod: the top drive. */
struct ch_servo_rec {
	struct bus_rec_head h;
	double omega1_rad_s;      /* measured top-drive speed */
	double omega1_cmd_rad_s;  /* speed commanded to the drive (after servod's ramp) */
	uint16_t statusword;      /* CiA 402 statusword (0x6041) */
	uint16_t controlword;     /* last controlword sent (0x6040) */
	uint16_t error_code;      /* last EMCY / 0x603F error code, 0 = none */
	uint8_t cia402_state;     /* enum in drivers/servo (switch-on-disabled ... fault) */
	uint8_t nmt_state;        /* CANopen NMT state of the drive */
	uint32_t flags;           /* CH_SERVO_* bits */
	uint32_t pad0;
	uint64_t emcy_count;
	uint64_t sdo_aborts;
};
enum {
	CH_SERVO_ENABLED = 1u << 0,       /* operation enabled */
	CH_SERVO_HEARTBEAT_LOST = 1u << 1,
	CH_SERVO_FAULT = 1u << 2,
	CH_SERVO_CMD_STALE = 1u << 3,     /* ramping down on its own authority */
	CH_SERVO_BUS_OFF = 1u << 4,
};

/* loadcelld: weight and torque on bit. */
struct ch_loadcell_rec {
	struct bus_rec_head h;
	double wob_n;             /* weight on bit, tared */
	double tob_nm;            /* torque on bit, tared */
	int32_t raw_force;        /* raw counts as received */
	int32_t raw_torque;
	uint32_t sample_counter;
	uint32_t flags;           /* CH_LOADCELL_* bits */
};
enum {
	CH_LOADCELL_TARED = 1u << 0,
	CH_LOADCELL_TARING = 1u << 1,
	CH_LOADCELL_OVER_RANGE = 1u << 2,
	CH_LOADCELL_STALE = 1u << 3,      /* no frame within its window */
	CH_LOADCELL_TARE_REJECTED = 1u << 4,
	CH_LOADCELL_BUS_OFF = 1u << 5,    /* its CAN controller bus-off or error-passive */
};

/* stepperd: the lead screw and carriage. Position + toward the rock. */
struct ch_stepper_rec {
	struct bus_rec_head h;
	double pos_m;             /* carriage position from its zero */
	double feed_m_s;          /* feed velocity being generated */
	double feed_cmd_m_s;      /* feed velocity commanded (from cmd) */
	int64_t pos_steps;        /* microsteps from zero */
	uint32_t limits;          /* CH_LIMIT_* bits */
	uint32_t state;           /* enum in drivers/stepper */
	uint64_t step_overruns;   /* pulses the generator could not place in time */
};
enum {
	CH_LIMIT_LOWER = 1u << 0, /* feed end */
	CH_LIMIT_UPPER = 1u << 1, /* retract end */
};

/* rtloop: the commands, one record per control cycle. */
struct ch_cmd_rec {
	struct bus_rec_head h;
	double feed_m_s;          /* feed velocity command, + toward the rock */
	double omega_cmd_rad_s;   /* top-drive speed command */
	uint32_t mode;            /* enum ctl_mode */
	uint32_t safety;          /* enum ctl_safety */
	uint32_t cause;           /* enum ctl_cause, latched trip cause */
	uint32_t tare_seq;        /* the operator's tare requests: loadcelld tares when it changes */
	uint64_t cycle;           /* control cycle number */
};

/* rtloop: everything the controller used and produced in one cycle. */
struct ch_ctl_rec {
	struct bus_rec_head h;
	uint64_t cycle;
	/* inputs as used (last good values) */
	double omega1_rad_s, omega2_rad_s, domega2_rad_s2, wob_n, tob_nm, pos_m;
	uint32_t chan_fresh;      /* per channel (enum ctl_chan): 2 bits, enum ctl_fresh */
	uint32_t limits;          /* CH_LIMIT_* */
	/* down-hole measurement as the law saw it */
	double omega2_held_rad_s, omega2_used_rad_s, domega2_used_rad_s2;
	/* WOB chain */
	double wob_setpoint_n, wob_sp_ramped_n, wob_corr_n, wob_ref_n, wob_ref_delayed_n;
	double feedback_raw_n, feedback_fade, pi_integrator_m_s, omega_setpoint_rad_s;
	/* commands */
	double feed_m_s, omega_cmd_rad_s;
	/* state */
	uint32_t mode, safety, cause, alarms, conditions, trips;
	/* estimators */
	double sss, sss_tob, windup_rad;
	uint32_t windup_contacts;
	uint32_t sweep_plateau;
	/* the cycle itself */
	int64_t wakeup_latency_ns;  /* actual - planned wake-up */
	int64_t compute_ns;         /* work of this cycle up to this record */
	uint64_t overruns;          /* cycles missed since start */
	int64_t wakeup_max_ns;      /* largest wake-up latency since start */
	uint32_t rt_flags;          /* CH_RT_* bits: how the cycle runs */
	uint32_t requests;          /* operator requests applied in this cycle */
};
enum {
	CH_RT_FIFO = 1u << 0,       /* the cycle runs SCHED_FIFO (else degraded) */
	CH_RT_MEMLOCK = 1u << 1,    /* memory is locked */
	CH_RT_DMA = 1u << 2,        /* /dev/cpu_dma_latency held at 0 */
};

/* rigsim (emulated and offline rig): the model's true state, one record per
 * model period (after missed wake-ups, the state after the catch-up), and
 * what the emulated devices did (so tests can compare what the drivers
 * report with what happened). */
struct ch_truth_rec {
	struct bus_rec_head h;    /* t_ns: the step's wall time (CLOCK_MONOTONIC) */
	double model_t_s;         /* the model's own time */
	double omega1_rad_s, omega2_rad_s, windup_rad;
	double wob_n, tob_nm, depth_m, carriage_m;
	double omega1_cmd_rad_s;  /* the top-drive speed command the model follows */
	uint64_t stop_contacts;
	uint32_t stop_contact;    /* 1 while the end stop presses */
	uint32_t limits;          /* CH_LIMIT_* as the switches read (faults included) */
	/* the lead screw (virtual GPIO chip) */
	int64_t carriage_steps;   /* net STEP rising edges, + toward the rock */
	uint64_t step_edges;      /* STEP rising edges seen */
	uint64_t steps_disabled;  /* STEP edges while the driver was disabled (ignored) */
	uint64_t gpio_lost;       /* gpio-out records lost (must stay 0) */
	uint32_t gpio_out;        /* GPIO_OUT_* levels last seen */
	uint32_t xbee_counter;    /* sample counter of the latest down-hole sample taken */
	/* the down-hole sensor's link */
	uint64_t xbee_samples;    /* samples taken (frames built) */
	uint64_t xbee_frames;     /* frames queued whole and good */
	uint64_t xbee_garbage_bursts, xbee_garbage_bytes;
	uint64_t xbee_bad_checksums, xbee_truncated, xbee_dropped;
	uint64_t xbee_overflows;  /* frames not queued: the pty's reader is not keeping up */
	uint64_t xbee_flushes;    /* the line was full (no reader) and its unread bytes dropped */
	uint64_t xbee_write_errors;
	uint64_t overruns;        /* model thread wake-ups missed (caught up, or slipped) */
	uint64_t slipped_steps;   /* steps not caught up (stalls beyond EMU_CATCH_UP_S) */
	uint64_t xbee_merged;     /* gyro samples of a catch-up not sent (only the latest was) */
	/* the CAN bus: the drive (enum cia402_state, enum co_nmt_state) and the load cell */
	uint32_t drive_state, drive_nmt;
	uint64_t can_rx, can_tx, can_tx_failed;
	uint64_t lc_frames, can_garbage;
};

_Static_assert(sizeof(struct ch_xbee_rec) % 8 == 0, "record size");
_Static_assert(sizeof(struct ch_servo_rec) % 8 == 0, "record size");
_Static_assert(sizeof(struct ch_loadcell_rec) % 8 == 0, "record size");
_Static_assert(sizeof(struct ch_stepper_rec) % 8 == 0, "record size");
_Static_assert(sizeof(struct ch_cmd_rec) % 8 == 0, "record size");
_Static_assert(sizeof(struct ch_ctl_rec) % 8 == 0, "record size");
_Static_assert(sizeof(struct ch_truth_rec) % 8 == 0, "record size");

#endif
