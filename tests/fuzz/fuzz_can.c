/*
 * fuzz_can.c - libFuzzer target: the CAN side of the rig.
 *
 * The input is a sequence of 13-byte records: identifier (4 bytes, flags
 * included), a length byte (len = b % 9, a real frame never says more than
 * 8; b / 9 = milliseconds that pass before the frame) and 8 data bytes.
 *
 * 1. The first record, through every pure decoder, checked:
 *    - NMT: every command encoded for the node reads back (id 0, len 2);
 *      heartbeat: a decoded state is one of the four and re-encodes to the
 *      same frame (the toggle bit aside); every state round-trips;
 *    - EMCY: decode, re-encode: the same frame, bit for bit;
 *    - SDO: a decoded request (response) re-encodes and decodes to the
 *      same transfer; expedited values fit their size;
 *    - PDO: a mapping from the input; an unpacked frame's values fit their
 *      widths and pack back to the same bytes;
 *    - CiA 402: the statusword's state; every state's own statusword
 *      decodes to it; the master's controlwords (cia402_next) take the
 *      emulated drive (cia402_apply) from any known state to operation
 *      enabled and to switch-on disabled within 8 steps;
 *    - load cell: a layout made from loadcelld's configuration keys (the
 *      input picks them within the schema's ranges): accepted by
 *      loadcelld_params_check() exactly when lc_layout_check() accepts it;
 *      on an accepted layout a decoded reading fits its fields, is
 *      raw * scale, and re-encodes (lc_encode) to the same field bytes and
 *      the same raw values, unclipped;
 *    - error frames: decoded bits are named.
 * 2. Every record, in order, into a running CANopen conversation: servod's
 *    master and the emulated drive wired to each other through a queue,
 *    time passing between records, the fuzzed frames delivered to both:
 *    every frame either receives lands in exactly one of its counters (the
 *    invariant of drive_emu.h and servod_master.h), the states stay within
 *    their enums, the commands stay finite.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/loadcell/lc_frame.h"
#include "drivers/loadcell/loadcelld_schema.h"
#include "drivers/servo/canopen.h"
#include "drivers/servo/cia402.h"
#include "drivers/servo/drive_emu.h"
#include "drivers/servo/servod_master.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CHECK(cond)                                                                          \
	do {                                                                                 \
		if (!(cond)) {                                                               \
			fprintf(stderr, "fuzz_can: %s:%d: check failed: %s\n", __FILE__,     \
				__LINE__, #cond);                                            \
			abort();                                                             \
		}                                                                            \
	} while (0)

#define REC 13

static void frame_of(const uint8_t *r, struct can_frame *f, int64_t *dt_ns)
{
	memset(f, 0, sizeof *f);
	memcpy(&f->can_id, r, 4);
	f->len = r[4] % 9;
	memcpy(f->data, r + 5, 8);
	/* bytes beyond the length are zero, as a received frame's are */
	memset(f->data + f->len, 0, 8 - f->len);
	if (dt_ns)
		*dt_ns = (int64_t)(r[4] / 9) * 1000000;
}

static bool same_frame(const struct can_frame *a, const struct can_frame *b)
{
	return a->can_id == b->can_id && a->len == b->len && !memcmp(a->data, b->data, a->len);
}

static bool sdo_equal(const struct co_sdo *a, const struct co_sdo *b)
{
	return a->kind == b->kind && a->index == b->index && a->sub == b->sub &&
	       a->size == b->size && a->value == b->value;
}

static void check_nmt_heartbeat(const struct can_frame *f, unsigned node)
{
	static const enum co_nmt_cmd cmds[] = { CO_NMT_START, CO_NMT_STOP, CO_NMT_PREOP,
						CO_NMT_RESET_NODE, CO_NMT_RESET_COMM };
	for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
		struct can_frame g;
		co_nmt_encode(&g, cmds[i], node);
		CHECK(g.can_id == CO_COB_NMT && g.len == 2 && g.data[0] == cmds[i] &&
		      g.data[1] == node);
	}
	static const enum co_nmt_state states[] = { CO_STATE_BOOTUP, CO_STATE_STOPPED,
						    CO_STATE_OPERATIONAL, CO_STATE_PREOP };
	for (size_t i = 0; i < sizeof states / sizeof states[0]; i++) {
		struct can_frame g;
		enum co_nmt_state st;
		co_heartbeat_encode(&g, node, states[i]);
		CHECK(co_heartbeat_decode(&g, node, &st) == 0 && st == states[i]);
		CHECK(strcmp(co_nmt_state_name(st), "unknown") != 0);
	}
	enum co_nmt_state st;
	if (co_heartbeat_decode(f, node, &st) == 0) {
		CHECK(st == CO_STATE_BOOTUP || st == CO_STATE_STOPPED ||
		      st == CO_STATE_OPERATIONAL || st == CO_STATE_PREOP);
		struct can_frame g;
		co_heartbeat_encode(&g, node, st);
		CHECK((f->can_id & CAN_SFF_MASK) == g.can_id && f->len == 1 &&
		      (f->data[0] & 0x7F) == g.data[0]);
	}
}

static void check_emcy(const struct can_frame *f, unsigned node)
{
	struct co_emcy e;
	if (co_emcy_decode(f, node, &e) != 0)
		return;
	CHECK(co_emcy_class(e.code) != NULL);
	struct can_frame g, h = *f;
	co_emcy_encode(&g, node, &e);
	h.can_id &= CAN_SFF_MASK;
	CHECK(same_frame(&g, &h));
}

static void check_sdo_value(const struct co_sdo *s)
{
	if (s->kind == CO_SDO_DOWNLOAD_REQ || s->kind == CO_SDO_UPLOAD_RESP) {
		CHECK(s->size >= 1 && s->size <= 4);
		if (s->size < 4)
			CHECK(s->value < (1u << (8 * s->size)));
	}
}

static void check_sdo(const struct can_frame *f, unsigned node)
{
	struct co_sdo s, t;
	struct can_frame g;
	if (co_sdo_decode_request(f, node, &s) == CO_SDO_OK) {
		CHECK(s.kind == CO_SDO_DOWNLOAD_REQ || s.kind == CO_SDO_UPLOAD_REQ ||
		      s.kind == CO_SDO_ABORT);
		check_sdo_value(&s);
		CHECK(co_sdo_encode_request(&g, node, &s) == 0);
		CHECK(co_sdo_decode_request(&g, node, &t) == CO_SDO_OK && sdo_equal(&s, &t));
	}
	if (co_sdo_decode_response(f, node, &s) == CO_SDO_OK) {
		CHECK(s.kind == CO_SDO_DOWNLOAD_RESP || s.kind == CO_SDO_UPLOAD_RESP ||
		      s.kind == CO_SDO_ABORT);
		check_sdo_value(&s);
		if (s.kind == CO_SDO_ABORT)
			CHECK(co_abort_text(s.value) != NULL);
		CHECK(co_sdo_encode_response(&g, node, &s) == 0);
		CHECK(co_sdo_decode_response(&g, node, &t) == CO_SDO_OK && sdo_equal(&s, &t));
	}
}

static void check_pdo(const struct can_frame *f, const uint8_t *r)
{
	struct co_pdo_map m = { (uint8_t)(r[1] % 10), { { 0 } } }; /* 9: refused */
	for (unsigned i = 0; i < 8; i++)
		m.e[i].bits = (uint8_t)(8u << (r[5 + i] % 3));
	int bytes = co_pdo_bytes(&m);
	uint32_t v[8];
	if (co_pdo_unpack(f, &m, v) < 0) {
		CHECK(bytes < 0 || f->len < bytes);
		return;
	}
	CHECK(bytes >= 0 && bytes <= f->len);
	for (unsigned i = 0; i < m.n; i++)
		if (m.e[i].bits < 32)
			CHECK(v[i] < (1u << m.e[i].bits));
	struct can_frame g;
	CHECK(co_pdo_pack(&g, f->can_id, &m, v) == 0);
	CHECK(g.len == bytes && !memcmp(g.data, f->data, (size_t)bytes));
}

static void check_cia402(const struct can_frame *f, const uint8_t *r)
{
	for (int s = CIA402_NOT_READY; s <= CIA402_FAULT; s++)
		CHECK(cia402_decode(cia402_statusword((enum cia402_state)s)) == s);
	uint16_t sw = (uint16_t)(f->data[0] | f->data[1] << 8);
	enum cia402_state from = cia402_decode(sw);
	CHECK(from >= CIA402_UNKNOWN && from <= CIA402_FAULT);
	if (from == CIA402_UNKNOWN)
		return;
	static const enum cia402_state targets[] = { CIA402_OPERATION_ENABLED,
						     CIA402_SWITCH_ON_DISABLED };
	for (size_t t = 0; t < 2; t++) {
		enum cia402_state s = from;
		uint16_t last = (uint16_t)(r[2] | r[3] << 8);
		int done = 0;
		for (int k = 0; k < 8 && !done; k++) {
			uint16_t cw = cia402_next(s, targets[t], last, &done);
			if (done)
				break;
			s = cia402_apply(s, cw, last);
			last = cw;
		}
		CHECK(s == targets[t]);
	}
}

/* loadcelld's keys within their schema ranges, from the record. */
static void layout_params(const uint8_t *r, struct loadcelld_params *p)
{
	memset(p, 0, sizeof *p);
	p->node = 1 + r[0] % 127;
	p->cob_id = (r[0] & 0x80) ? (int)((r[1] | r[2] << 8) & 0x7FF) : 0;
	p->force_offset = r[5] % 8;
	p->force_bytes = 1 + (r[5] >> 3) % 4;
	p->force_signed = r[5] & 0x20;
	p->force_big_endian = r[5] & 0x40;
	p->force_lsb_n = ldexp(1.0 + r[6] / 256.0, (int)(r[7] % 60) - 40); /* 1e-12..1e6 */
	p->torque_offset = r[8] % 8;
	p->torque_bytes = 1 + (r[8] >> 3) % 4;
	p->torque_signed = r[8] & 0x20;
	p->torque_big_endian = r[8] & 0x40;
	p->torque_lsb_nm = ldexp(1.0 + r[9] / 256.0, (int)(r[10] % 60) - 40);
	if (r[3] & 0x80)
		p->force_lsb_n = -p->force_lsb_n; /* out of the schema's range: the layout's own check */
	p->period_s = 0.001;
	p->stale_s = 0.01;
	p->capacity = 1024;
}

static int32_t field_min(const struct lc_field *f)
{
	return f->is_signed ? (int32_t)-(INT64_C(1) << (8 * f->bytes - 1)) : 0;
}

static void check_field(const struct lc_field *fl, int32_t raw, double si)
{
	if (fl->bytes < 4 || fl->is_signed) {
		int64_t lo = field_min(fl);
		int64_t hi = fl->is_signed ? (INT64_C(1) << (8 * fl->bytes - 1)) - 1
					   : (INT64_C(1) << (8 * fl->bytes)) - 1;
		CHECK(raw >= lo && raw <= hi);
		CHECK(si == (double)raw * fl->si_per_count);
	} else {
		CHECK(si == (double)(uint32_t)raw * fl->si_per_count);
	}
	CHECK(isfinite(si));
}

static void check_loadcell(const struct can_frame *f, const uint8_t *r)
{
	struct loadcelld_params p;
	layout_params(r, &p);
	struct lc_layout l;
	loadcelld_layout(&p, &l);
	const char *why = lc_layout_check(&l);
	CHECK((loadcelld_params_check(&p) == NULL) == (why == NULL));
	if (why)
		return; /* loadcelld refuses the file: nothing is ever decoded with it */
	/* the frame on the layout's own identifier too, so decoding is reached */
	struct can_frame fs[2] = { *f, *f };
	fs[1].can_id = l.cob_id;
	for (int k = 0; k < 2; k++) {
		struct lc_reading rd;
		enum lc_verdict v = lc_decode(&l, &fs[k], &rd);
		CHECK(v == LC_OK || v == LC_OTHER_ID || v == LC_TOO_SHORT);
		if (v != LC_OK)
			continue;
		check_field(&l.force, rd.raw_force, rd.force_n);
		check_field(&l.torque, rd.raw_torque, rd.torque_nm);
		struct can_frame g;
		bool clipped = true;
		lc_encode(&l, rd.force_n, rd.torque_nm, &g, &clipped);
		CHECK(!clipped && g.can_id == l.cob_id && g.len <= fs[k].len);
		for (unsigned i = 0; i < l.force.bytes; i++)
			CHECK(g.data[l.force.offset + i] == fs[k].data[l.force.offset + i]);
		for (unsigned i = 0; i < l.torque.bytes; i++)
			CHECK(g.data[l.torque.offset + i] == fs[k].data[l.torque.offset + i]);
		struct lc_reading back;
		CHECK(lc_decode(&l, &g, &back) == LC_OK);
		CHECK(back.raw_force == rd.raw_force && back.raw_torque == rd.raw_torque);
	}
}

static void check_error_frame(const struct can_frame *f)
{
	uint32_t bits = can_error_decode(f);
	for (int b = 0; b < 32; b++)
		if (bits & (1u << b))
			CHECK(can_error_name(1u << b) != NULL);
}

/* 2.: the conversation. Frames in flight between the two sides. */
#define QMAX 64
struct queue {
	struct can_frame f[QMAX];
	size_t n;
	uint64_t dropped;
};
static struct queue to_drive, to_master;

static void push(struct queue *q, const struct can_frame *f)
{
	if (q->n < QMAX)
		q->f[q->n++] = *f;
	else
		q->dropped++; /* a bus with no room: the frame is lost, as on a real one */
}

static void drive_send(void *arg, const struct can_frame *f)
{
	(void)arg;
	push(&to_master, f);
}

static void master_send(void *arg, const struct can_frame *f)
{
	(void)arg;
	push(&to_drive, f);
}

static void master_log(void *arg, const char *line)
{
	(void)arg;
	CHECK(line && strlen(line) < SERVOD_LOG_MAX);
}

static uint64_t drive_rx, master_rx;

static uint64_t drive_counted(const struct drive_emu *d)
{
	return d->n.nmt_commands + d->n.ignored + d->n.sdo_requests + d->n.rpdos +
	       d->n.rpdos_ignored;
}

static uint64_t master_counted(const struct servod_master *m)
{
	return m->n.heartbeats + m->n.emcys + m->n.tpdos + m->n.sdo_frames + m->n.error_frames +
	       m->n.ignored;
}

static void deliver(struct drive_emu *d, struct servod_master *m, int64_t now_ns)
{
	for (int round = 0; round < 8 && (to_drive.n || to_master.n); round++) {
		static struct queue a, b;
		a = to_drive;
		b = to_master;
		to_drive.n = to_master.n = 0;
		for (size_t i = 0; i < a.n; i++, drive_rx++)
			drive_emu_rx(d, &a.f[i], now_ns);
		for (size_t i = 0; i < b.n; i++, master_rx++)
			servod_master_rx(m, &b.f[i], now_ns);
	}
}

static void check_sides(const struct drive_emu *d, const struct servod_master *m,
			const struct ch_servo_rec *rec)
{
	CHECK(drive_counted(d) == drive_rx);
	CHECK(master_counted(m) == master_rx);
	CHECK(d->state >= CIA402_UNKNOWN && d->state <= CIA402_FAULT);
	CHECK(d->nmt == CO_STATE_BOOTUP || d->nmt == CO_STATE_STOPPED ||
	      d->nmt == CO_STATE_OPERATIONAL || d->nmt == CO_STATE_PREOP);
	CHECK(isfinite(drive_emu_speed_cmd(d)));
	CHECK(m->phase >= SERVOD_WAIT_BOOT && m->phase <= SERVOD_DONE);
	CHECK(m->state >= CIA402_UNKNOWN && m->state <= CIA402_FAULT);
	CHECK(isfinite(m->out_rad_s));
	CHECK(!isinf(rec->omega1_rad_s)); /* NaN: no fresh TPDO */
	CHECK(isfinite(rec->omega1_cmd_rad_s));
}

static void conversation(const uint8_t *data, size_t size)
{
	const unsigned node = 1 + data[0] % 127;
	struct drive_emu d;
	struct servod_master m;
	const struct drive_emu_params dp = { .node = node, .vel_lsb_rad_s = 1e-3,
					     .heartbeat_ms = 100, .tpdo_ms = 2 };
	const struct servod_master_cfg mc = {
		.node = node, .vel_lsb_rad_s = 1e-3, .ramp_rad_s2 = 50, .stale_ramp_rad_s2 = 100,
		.heartbeat_ms = 100, .tpdo_ms = 2, .heartbeat_timeout_ns = 150000000,
		.sdo_timeout_ns = 20000000, .sdo_retries = 2, .fault_reset_ns = 100000000,
		.fault_resets_max = 3,
	};
	to_drive.n = to_master.n = 0;
	drive_rx = master_rx = 0;
	int64_t now = 1000000000;
	drive_emu_init(&d, &dp, drive_send, NULL, now);
	servod_master_init(&m, &mc, master_send, master_log, NULL, now);
	struct ch_servo_rec rec;
	memset(&rec, 0, sizeof rec);
	double omega = 0;
	int periods = 0; /* bounded: 64 records, 0.4 s (RUN is reached in 0.1 s) */
	for (size_t at = 0; at + REC <= size && at < 64 * REC; at += REC) {
		struct can_frame f;
		int64_t dt;
		frame_of(data + at, &f, &dt);
		/* time passes in 1 ms periods, as servod's */
		for (int64_t t = 0; t < dt && periods < 400; t += 1000000, periods++) {
			now += 1000000;
			drive_emu_tick(&d, now, omega);
			omega = drive_emu_speed_cmd(&d); /* an ideal motor */
			servod_master_period(&m, now, true, 10.0, &rec);
			deliver(&d, &m, now);
		}
		/* the fuzzed frame seen by both sides of the bus */
		push(&to_drive, &f);
		push(&to_master, &f);
		deliver(&d, &m, now);
		check_sides(&d, &m, &rec);
	}
	servod_master_stop(&m, now);
	for (int k = 0; k < 50; k++) {
		now += 1000000;
		drive_emu_tick(&d, now, omega);
		omega = drive_emu_speed_cmd(&d);
		servod_master_period(&m, now, false, 0, &rec);
		deliver(&d, &m, now);
	}
	check_sides(&d, &m, &rec);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < REC)
		return 0;
	struct can_frame f;
	frame_of(data, &f, NULL);
	unsigned node = (data[0] & 0x7F) ? (data[0] & 0x7F) : 1;
	check_nmt_heartbeat(&f, node);
	check_emcy(&f, node);
	check_sdo(&f, node);
	check_pdo(&f, data);
	check_cia402(&f, data);
	check_loadcell(&f, data);
	check_error_frame(&f);
	conversation(data, size);
	return 0;
}
