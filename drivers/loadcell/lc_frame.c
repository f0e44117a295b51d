/*
 * lc_frame.c - load-cell frame decoding, and the encoding the emulated load
 * cell sends (see lc_frame.h).
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "drivers/loadcell/lc_frame.h"

void lc_layout_default(struct lc_layout *l, unsigned node)
{
	*l = (struct lc_layout){
		.cob_id = 0x180u + node,
		.force = { .offset = 0, .bytes = 4, .is_signed = true, .si_per_count = 1e-3 },
		.torque = { .offset = 4, .bytes = 4, .is_signed = true, .si_per_count = 1e-6 },
	};
}

static const char *field_check(const struct lc_field *f)
{
	if (f->bytes < 1 || f->bytes > 4)
		return "field width must be 1 to 4 bytes";
	if (f->offset + f->bytes > CAN_MAX_DLEN)
		return "field runs past the 8-byte payload";
	if (!isfinite(f->si_per_count) || f->si_per_count == 0)
		return "scale (SI per count) must be a non-zero number";
	return NULL;
}

const char *lc_layout_check(const struct lc_layout *l)
{
	if (l->cob_id > CAN_SFF_MASK)
		return "COB-ID must be an 11-bit identifier";
	const char *why = field_check(&l->force);
	if (why)
		return why;
	why = field_check(&l->torque);
	if (why)
		return why;
	if (l->force.offset < l->torque.offset + l->torque.bytes &&
	    l->torque.offset < l->force.offset + l->force.bytes)
		return "force and torque fields overlap";
	return NULL;
}

static int32_t field(const struct lc_field *f, const uint8_t *d)
{
	uint32_t v = 0;
	for (unsigned i = 0; i < f->bytes; i++) {
		unsigned b = f->big_endian ? i : f->bytes - 1 - i;
		v = v << 8 | d[f->offset + b];
	}
	if (f->is_signed && f->bytes < 4 && (v & (1u << (8 * f->bytes - 1))))
		v |= ~((1u << (8 * f->bytes)) - 1u); /* sign-extend */
	return (int32_t)v;
}

enum lc_verdict lc_decode(const struct lc_layout *l, const struct can_frame *f,
			  struct lc_reading *r)
{
	if ((f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) ||
	    (f->can_id & CAN_SFF_MASK) != l->cob_id)
		return LC_OTHER_ID;
	unsigned need_f = (unsigned)l->force.offset + l->force.bytes;
	unsigned need_t = (unsigned)l->torque.offset + l->torque.bytes;
	if (f->len < need_f || f->len < need_t)
		return LC_TOO_SHORT;
	r->raw_force = field(&l->force, f->data);
	r->raw_torque = field(&l->torque, f->data);
	/* an unsigned 32-bit field above INT32_MAX keeps its value in SI */
	double rf = l->force.is_signed || l->force.bytes < 4 ? (double)r->raw_force
							      : (double)(uint32_t)r->raw_force;
	double rt = l->torque.is_signed || l->torque.bytes < 4 ? (double)r->raw_torque
								: (double)(uint32_t)r->raw_torque;
	r->force_n = rf * l->force.si_per_count;
	r->torque_nm = rt * l->torque.si_per_count;
	return LC_OK;
}

/* Rounds v / lsb to the field's range; true when it had to clamp. */
static bool put_field(const struct lc_field *fl, double v, uint8_t *d)
{
	double c = round(v / fl->si_per_count);
	unsigned bits = 8u * fl->bytes;
	double lo = fl->is_signed ? -ldexp(1.0, (int)bits - 1) : 0;
	double hi = fl->is_signed ? ldexp(1.0, (int)bits - 1) - 1 : ldexp(1.0, (int)bits) - 1;
	bool clipped = !(c >= lo && c <= hi);
	if (c < lo || c != c)
		c = lo;
	if (c > hi)
		c = hi;
	uint32_t u = c < 0 ? (uint32_t)(int32_t)(int64_t)c : (uint32_t)(uint64_t)c;
	for (unsigned i = 0; i < fl->bytes; i++) {
		unsigned shift = 8u * (fl->big_endian ? fl->bytes - 1 - i : i);
		d[fl->offset + i] = (uint8_t)(u >> shift);
	}
	return clipped;
}

void lc_encode(const struct lc_layout *l, double force_n, double torque_nm, struct can_frame *f,
	       bool *clipped)
{
	memset(f, 0, sizeof *f);
	f->can_id = l->cob_id;
	unsigned end_f = (unsigned)l->force.offset + l->force.bytes;
	unsigned end_t = (unsigned)l->torque.offset + l->torque.bytes;
	f->len = (uint8_t)(end_f > end_t ? end_f : end_t);
	bool a = put_field(&l->force, force_n, f->data);
	bool b = put_field(&l->torque, torque_nm, f->data);
	if (clipped)
		*clipped = a || b;
}
