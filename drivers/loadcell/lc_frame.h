/*
 * lc_frame.h - the load cell's CAN frame as configured: which COB-ID, where
 * force and torque sit in the payload (offset, width, signedness, byte
 * order) and the SI value of one count. Default: a CANopen TPDO1 of two
 * little-endian int32, force in mN and torque in uN*m. Pure decoding.
 *
 * Invariants: a layout is checked once (lc_layout_check) so decoding never
 * reads past the frame's 8 bytes; a frame of another identifier or shorter
 * than the layout needs is refused, never half-read.
 */
#ifndef RTRIG_DRIVERS_LOADCELL_FRAME_H
#define RTRIG_DRIVERS_LOADCELL_FRAME_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

struct lc_field {
	uint8_t offset;     /* first byte in the payload */
	uint8_t bytes;      /* 1, 2, 3 or 4 */
	bool is_signed;
	bool big_endian;
	double si_per_count; /* N (force) or N*m (torque) per count */
};

struct lc_layout {
	canid_t cob_id;     /* 11-bit identifier */
	struct lc_field force, torque;
};

/* The default: TPDO1 of node `node`, int32 LE at 0 (mN) and 4 (uN*m). */
void lc_layout_default(struct lc_layout *l, unsigned node);

/* NULL when usable, else why not (static text). */
const char *lc_layout_check(const struct lc_layout *l);

enum lc_verdict { LC_OK, LC_OTHER_ID, LC_TOO_SHORT };

struct lc_reading {
	int32_t raw_force, raw_torque; /* counts as received (sign-extended) */
	double force_n, torque_nm;     /* raw * si_per_count, before tare */
};

enum lc_verdict lc_decode(const struct lc_layout *l, const struct can_frame *f,
			  struct lc_reading *r);

/* The inverse, for the emulated load cell: a frame carrying force_n and
 * torque_nm in the layout, each rounded to its count and clamped to its
 * field's range (*clipped set when one was). Its length is the layout's end. */
void lc_encode(const struct lc_layout *l, double force_n, double torque_nm, struct can_frame *f,
	       bool *clipped);

#endif
