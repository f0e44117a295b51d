/*
 * drive_emu.c - the emulated CiA 402 drive, CANopen slave side (see
 * drive_emu.h for the contract: objects, PDOs, NMT, 402, EMCY, hooks).
 *
 * Choices inside the contract:
 *  - After init and after reset node the drive is in NMT pre-operational,
 *    402 switch-on-disabled, mode of operation 0 (none: servod writes 3),
 *    both PDOs valid with the default mappings, TPDO1 type 255.
 *  - Reset communication restores only the communication objects (0x1017,
 *    0x1400, 0x1600, 0x1800, 0x1A00) and sends the boot-up; the drive's own
 *    state is kept, as CiA 301 has it.
 *  - In NMT stopped only NMT commands are served (SDO requests and RPDOs
 *    are counted in `ignored` / `rpdos_ignored`).
 *  - The silent hook suppresses every heartbeat (the boot-up too) and
 *    TPDO1, while their timers keep running, so a drive that comes back
 *    resumes on its own period. It survives a reset node (it is the test's
 *    fault, not the drive's setting).
 *  - drive_emu_fault() goes to FAULT at once (no fault-reaction phase) and
 *    the demand drops to 0.
 *  - The master's heartbeat is consumed as CiA 301 has it (0x1016.1: the
 *    master's node id and a time in ms; monitoring starts with the first
 *    heartbeat received and stops at a heartbeat event until the next one).
 *    A heartbeat event sends EMCY 0x8130 and, in operation enabled or
 *    quick stop, applies 0x6007 (abort connection option, CiA 402): 0 none,
 *    1 fault, 2 disable voltage (switch-on disabled), 3 quick stop; each
 *    of 1..3 drops the demand to 0, so a drive whose master died or hung
 *    does not keep turning. 0x6007 defaults to 1, 0x1016.1 to 0 (off).
 *  - A valid PDO's COB-ID can only be made not valid (bit 31) by a write;
 *    changing the identifier of a valid PDO aborts 0x06090030, as does an
 *    extended (bit 29) identifier or a transmission type other than 254/255
 *    (no SYNC here).
 *
 * Invariants: no allocation; each call does work bounded by one frame's
 * objects (at most 8 mapped entries); every received frame lands in
 * exactly one counter: sdo_requests, rpdos, rpdos_ignored, nmt_commands or
 * ignored.
 */
#include <math.h>
#include <string.h>

#include "drivers/servo/drive_emu.h"

#define DEVICE_TYPE 0x00020192u /* CiA 402, servo drive */
#define COB_INVALID 0x80000000u
#define COB_EXT 0x20000000u

enum access { RO, RW };

/* One object of the dictionary: where it lives in struct drive_emu. */
struct obj {
	uint16_t index;
	uint8_t sub;
	uint8_t bytes;
	enum access access;
	uint8_t pdo; /* 'R': may be mapped into the RPDO, 'T' into the TPDO, 'B' both */
};

static const struct obj objs[] = {
	{ 0x1000, 0, 4, RO, 0 },
	{ 0x1001, 0, 1, RO, 0 },
	{ 0x1016, 0, 1, RO, 0 },
	{ 0x1016, 1, 4, RW, 0 },
	{ 0x1017, 0, 2, RW, 0 },
	{ 0x1400, 0, 1, RO, 0 },
	{ 0x1400, 1, 4, RW, 0 },
	{ 0x1800, 0, 1, RO, 0 },
	{ 0x1800, 1, 4, RW, 0 },
	{ 0x1800, 2, 1, RW, 0 },
	{ 0x1800, 5, 2, RW, 0 },
	{ CIA402_OBJ_ERROR_CODE, 0, 2, RO, 'T' },
	{ CIA402_OBJ_ABORT_OPTION, 0, 2, RW, 0 },
	{ CIA402_OBJ_CONTROLWORD, 0, 2, RW, 'B' },
	{ CIA402_OBJ_STATUSWORD, 0, 2, RO, 'T' },
	{ CIA402_OBJ_MODE, 0, 1, RW, 'B' },
	{ CIA402_OBJ_MODE_DISPLAY, 0, 1, RO, 'T' },
	{ CIA402_OBJ_VELOCITY_ACTUAL, 0, 4, RO, 'T' },
	{ CIA402_OBJ_TARGET_VELOCITY, 0, 4, RW, 'B' },
	{ CIA402_OBJ_PROFILE_ACCEL, 0, 4, RW, 'B' },
	{ CIA402_OBJ_PROFILE_DECEL, 0, 4, RW, 'B' },
};
#define NOBJS (sizeof objs / sizeof objs[0])

static bool is_map_index(uint16_t index)
{
	return index == 0x1600 || index == 0x1A00;
}

/* The object (index, sub), or NULL with *abort set (no object / no sub). */
static const struct obj *find(uint16_t index, uint8_t sub, uint32_t *abort)
{
	bool index_seen = false;
	for (size_t i = 0; i < NOBJS; i++) {
		if (objs[i].index != index)
			continue;
		index_seen = true;
		if (objs[i].sub == sub)
			return &objs[i];
	}
	*abort = index_seen ? CO_ABORT_NO_SUB : CO_ABORT_NO_OBJECT;
	return NULL;
}

static void emit(struct drive_emu *d, const struct can_frame *f)
{
	d->send(d->arg, f);
}

static void send_heartbeat(struct drive_emu *d)
{
	if (d->silent)
		return;
	struct can_frame f;
	co_heartbeat_encode(&f, d->p.node, d->nmt);
	emit(d, &f);
	d->n.heartbeats++;
}

static void send_emcy(struct drive_emu *d, uint16_t code)
{
	struct co_emcy e = { .code = code, .reg = d->error_reg };
	struct can_frame f;
	co_emcy_encode(&f, d->p.node, &e);
	emit(d, &f);
	d->n.emcys++;
}

static void default_maps(struct drive_emu *d)
{
	d->rpdo_map = (struct co_pdo_map){ .n = 2,
					   .e = { { CIA402_OBJ_CONTROLWORD, 0, 16 },
						  { CIA402_OBJ_TARGET_VELOCITY, 0, 32 } } };
	d->tpdo_map = (struct co_pdo_map){ .n = 2,
					   .e = { { CIA402_OBJ_STATUSWORD, 0, 16 },
						  { CIA402_OBJ_VELOCITY_ACTUAL, 0, 32 } } };
}

/* Communication objects to their defaults, then the boot-up: pre-operational. */
static void reset_comm(struct drive_emu *d, int64_t now_ns)
{
	d->heartbeat_ms = d->p.heartbeat_ms;
	d->hb_consumer = 0;
	d->master_hb_ns = 0;
	d->rpdo_cob = CO_COB_RPDO(1) + d->p.node;
	d->tpdo_cob = CO_COB_TPDO(1) + d->p.node;
	d->tpdo_type = 255;
	d->tpdo_ms = d->p.tpdo_ms;
	default_maps(d);
	d->nmt = CO_STATE_BOOTUP;
	send_heartbeat(d);
	d->nmt = CO_STATE_PREOP;
	d->next_heartbeat_ns = now_ns + (int64_t)d->heartbeat_ms * 1000000;
	d->next_tpdo_ns = now_ns + (int64_t)d->tpdo_ms * 1000000;
}

/* The application (the drive itself) to its defaults. */
static void reset_app(struct drive_emu *d, int64_t now_ns)
{
	d->state = CIA402_SWITCH_ON_DISABLED;
	d->controlword = 0;
	d->last_cw = 0;
	d->mode = 0;
	d->target_vel = 0;
	d->vel_actual = 0;
	d->profile_accel = 0;
	d->profile_decel = 0;
	d->error_code = 0;
	d->error_reg = 0;
	d->abort_option = 1;
	d->demand_rad_s = 0;
	d->last_tick_ns = now_ns;
}

void drive_emu_init(struct drive_emu *d, const struct drive_emu_params *p, drive_emu_send_fn send_fn,
		    void *arg, int64_t now_ns)
{
	memset(d, 0, sizeof *d);
	d->p = *p;
	d->send = send_fn;
	d->arg = arg;
	reset_app(d, now_ns);
	reset_comm(d, now_ns);
}

static uint16_t statusword(const struct drive_emu *d)
{
	return cia402_statusword(d->state);
}

/* The value of a readable object (index, sub known to exist). */
static uint32_t read_obj(const struct drive_emu *d, uint16_t index, uint8_t sub)
{
	switch (index) {
	case 0x1000: return DEVICE_TYPE;
	case 0x1001: return d->error_reg;
	case 0x1016: return sub == 0 ? 1 : d->hb_consumer;
	case 0x1017: return d->heartbeat_ms;
	case 0x1400: return sub == 0 ? 1 : d->rpdo_cob;
	case 0x1800:
		switch (sub) {
		case 0: return 5;
		case 1: return d->tpdo_cob;
		case 2: return d->tpdo_type;
		default: return d->tpdo_ms;
		}
	case CIA402_OBJ_ERROR_CODE: return d->error_code;
	case CIA402_OBJ_ABORT_OPTION: return (uint16_t)d->abort_option;
	case CIA402_OBJ_CONTROLWORD: return d->controlword;
	case CIA402_OBJ_STATUSWORD: return statusword(d);
	case CIA402_OBJ_MODE: return (uint8_t)d->mode;
	case CIA402_OBJ_MODE_DISPLAY: return (uint8_t)d->mode;
	case CIA402_OBJ_VELOCITY_ACTUAL: return (uint32_t)d->vel_actual;
	case CIA402_OBJ_TARGET_VELOCITY: return (uint32_t)d->target_vel;
	case CIA402_OBJ_PROFILE_ACCEL: return d->profile_accel;
	case CIA402_OBJ_PROFILE_DECEL: return d->profile_decel;
	}
	return 0;
}

static void write_controlword(struct drive_emu *d, uint16_t cw)
{
	enum cia402_state was = d->state;
	d->state = cia402_apply(d->state, cw, d->last_cw);
	if (was == CIA402_FAULT && d->state != CIA402_FAULT) {
		d->error_code = 0;
		d->error_reg = 0;
		d->n.fault_resets++;
		send_emcy(d, 0x0000);
	}
	d->controlword = cw;
	d->last_cw = cw;
}

/* Writes a writable application object (also from the RPDO); 0 or an abort. */
static uint32_t write_app(struct drive_emu *d, uint16_t index, uint32_t v)
{
	switch (index) {
	case CIA402_OBJ_CONTROLWORD: write_controlword(d, (uint16_t)v); return 0;
	case CIA402_OBJ_MODE:
		if ((int8_t)v != CIA402_MODE_PROFILE_VELOCITY)
			return CO_ABORT_RANGE;
		d->mode = (int8_t)v;
		return 0;
	case CIA402_OBJ_TARGET_VELOCITY: d->target_vel = (int32_t)v; return 0;
	case CIA402_OBJ_ABORT_OPTION:
		if ((int16_t)v < 0 || (int16_t)v > 3)
			return CO_ABORT_RANGE;
		d->abort_option = (int16_t)v;
		return 0;
	case CIA402_OBJ_PROFILE_ACCEL: d->profile_accel = v; return 0;
	case CIA402_OBJ_PROFILE_DECEL: d->profile_decel = v; return 0;
	}
	return CO_ABORT_GENERAL;
}

static uint32_t write_cob(uint32_t *cob, uint32_t v)
{
	if (v & COB_EXT)
		return CO_ABORT_RANGE;
	bool valid_now = !(*cob & COB_INVALID), valid_new = !(v & COB_INVALID);
	if (valid_now && valid_new && (v & CAN_SFF_MASK) != (*cob & CAN_SFF_MASK))
		return CO_ABORT_RANGE; /* a valid PDO's identifier cannot change */
	*cob = v & (COB_INVALID | CAN_SFF_MASK);
	return 0;
}

static uint32_t write_comm(struct drive_emu *d, uint16_t index, uint8_t sub, uint32_t v,
			   int64_t now_ns)
{
	switch (index) {
	case 0x1016:
		if (v & 0xff800000u || (v >> 16 & 0x7f) == 0 || (v >> 16 & 0x7f) == d->p.node)
			return CO_ABORT_RANGE; /* a node id 1..127 other than ours */
		d->hb_consumer = v;
		d->master_hb_ns = 0; /* monitoring starts with its next heartbeat */
		return 0;
	case 0x1017:
		d->heartbeat_ms = (uint16_t)v;
		d->next_heartbeat_ns = now_ns + (int64_t)d->heartbeat_ms * 1000000;
		return 0;
	case 0x1400: return write_cob(&d->rpdo_cob, v);
	case 0x1800:
		if (sub == 1)
			return write_cob(&d->tpdo_cob, v);
		if (sub == 2) {
			if (v != 254 && v != 255)
				return CO_ABORT_RANGE;
			d->tpdo_type = (uint8_t)v;
			return 0;
		}
		d->tpdo_ms = (uint16_t)v;
		d->next_tpdo_ns = now_ns + (int64_t)d->tpdo_ms * 1000000;
		return 0;
	}
	return CO_ABORT_GENERAL;
}

/* A mapping entry's verdict for the PDO of kind 'R' or 'T'. */
static bool mappable(uint32_t word, uint8_t kind)
{
	struct co_map_entry e = { (uint16_t)(word >> 16), (uint8_t)(word >> 8), (uint8_t)word };
	uint32_t abort;
	const struct obj *o = find(e.index, e.sub, &abort);
	return o && o->pdo && (o->pdo == 'B' || o->pdo == kind) && e.bits == 8u * o->bytes;
}

/* SDO on 0x1600 / 0x1A00: upload (write = false) or download of v. */
static uint32_t map_access(struct drive_emu *d, uint16_t index, uint8_t sub, bool write,
			   uint8_t size, uint32_t *v)
{
	bool rx = index == 0x1600;
	struct co_pdo_map *m = rx ? &d->rpdo_map : &d->tpdo_map;
	bool valid = !((rx ? d->rpdo_cob : d->tpdo_cob) & COB_INVALID);
	if (sub > 8)
		return CO_ABORT_NO_SUB;
	if (!write) {
		*v = sub == 0 ? m->n : co_map_word(&m->e[sub - 1]);
		return 0;
	}
	if (size != (sub == 0 ? 1 : 4))
		return CO_ABORT_LENGTH;
	if (valid)
		return CO_ABORT_STATE; /* the PDO must be made not valid first */
	if (sub == 0) {
		if (*v > 8)
			return CO_ABORT_PDO_MAPPING;
		struct co_pdo_map t = *m;
		t.n = (uint8_t)*v;
		for (unsigned i = 0; i < t.n; i++)
			if (!mappable(co_map_word(&t.e[i]), rx ? 'R' : 'T'))
				return CO_ABORT_PDO_MAPPING;
		if (co_pdo_bytes(&t) < 0)
			return CO_ABORT_PDO_MAPPING; /* more than 64 bits */
		m->n = t.n;
		return 0;
	}
	if (m->n != 0)
		return CO_ABORT_STATE; /* entries change only while the count is 0 */
	if (!mappable(*v, rx ? 'R' : 'T'))
		return CO_ABORT_PDO_MAPPING;
	m->e[sub - 1] = (struct co_map_entry){ (uint16_t)(*v >> 16), (uint8_t)(*v >> 8), (uint8_t)*v };
	return 0;
}

/* Serves one SDO request; the response to send, or an abort. */
static struct co_sdo serve_sdo(struct drive_emu *d, const struct co_sdo *q, int64_t now_ns)
{
	struct co_sdo r = { .index = q->index, .sub = q->sub };
	uint32_t abort = 0, v = q->value;
	bool write = q->kind == CO_SDO_DOWNLOAD_REQ;
	if (is_map_index(q->index)) {
		abort = map_access(d, q->index, q->sub, write, q->size, &v);
		if (!abort && !write) {
			r.kind = CO_SDO_UPLOAD_RESP;
			r.size = q->sub == 0 ? 1 : 4;
			r.value = v;
		}
	} else {
		const struct obj *o = find(q->index, q->sub, &abort);
		if (o && !write) {
			r.kind = CO_SDO_UPLOAD_RESP;
			r.size = o->bytes;
			r.value = read_obj(d, q->index, q->sub);
		} else if (o && o->access == RO) {
			abort = CO_ABORT_READ_ONLY;
		} else if (o && q->size != o->bytes) {
			abort = CO_ABORT_LENGTH;
		} else if (o) {
			abort = q->index >= 0x2000 ? write_app(d, q->index, v)
						   : write_comm(d, q->index, q->sub, v, now_ns);
		}
	}
	if (abort) {
		d->n.sdo_aborts++;
		return (struct co_sdo){ .kind = CO_SDO_ABORT, .index = q->index, .sub = q->sub,
					.value = abort };
	}
	if (write)
		r.kind = CO_SDO_DOWNLOAD_RESP;
	return r;
}

static void rx_sdo(struct drive_emu *d, const struct can_frame *f, int64_t now_ns)
{
	struct co_sdo q, r;
	enum co_sdo_verdict v = co_sdo_decode_request(f, d->p.node, &q);
	if (v == CO_SDO_BAD_LENGTH || d->nmt == CO_STATE_STOPPED) {
		d->n.ignored++;
		return;
	}
	d->n.sdo_requests++;
	if (v == CO_SDO_OK && q.kind == CO_SDO_ABORT)
		return; /* the client gave up: nothing to answer */
	if (v == CO_SDO_UNSUPPORTED) {
		/* index and sub sit at the same place in every SDO frame */
		d->n.sdo_aborts++;
		r = (struct co_sdo){ .kind = CO_SDO_ABORT, .index = q.index, .sub = q.sub,
				     .value = CO_ABORT_BAD_COMMAND };
	} else {
		r = serve_sdo(d, &q, now_ns);
	}
	struct can_frame out;
	if (co_sdo_encode_response(&out, d->p.node, &r) == 0)
		emit(d, &out);
}

static void rx_rpdo(struct drive_emu *d, const struct can_frame *f)
{
	uint32_t v[8];
	if (d->nmt != CO_STATE_OPERATIONAL || (d->rpdo_cob & COB_INVALID) ||
	    co_pdo_unpack(f, &d->rpdo_map, v) < 0) {
		d->n.rpdos_ignored++;
		return;
	}
	for (unsigned i = 0; i < d->rpdo_map.n; i++) {
		uint32_t x = v[i];
		if (d->rpdo_map.e[i].bits == 8)
			x = (uint32_t)(int32_t)(int8_t)x;
		(void)write_app(d, d->rpdo_map.e[i].index, x); /* mapped: writable */
	}
	d->n.rpdos++;
}

static void rx_nmt(struct drive_emu *d, const struct can_frame *f, int64_t now_ns)
{
	if (f->len != 2 || (f->data[1] != 0 && f->data[1] != d->p.node)) {
		d->n.ignored++;
		return;
	}
	switch (f->data[0]) {
	case CO_NMT_START: d->nmt = CO_STATE_OPERATIONAL; break;
	case CO_NMT_STOP: d->nmt = CO_STATE_STOPPED; break;
	case CO_NMT_PREOP: d->nmt = CO_STATE_PREOP; break;
	case CO_NMT_RESET_NODE:
		reset_app(d, now_ns);
		reset_comm(d, now_ns);
		break;
	case CO_NMT_RESET_COMM: reset_comm(d, now_ns); break;
	default: d->n.ignored++; return;
	}
	d->n.nmt_commands++;
}

void drive_emu_rx(struct drive_emu *d, const struct can_frame *f, int64_t now_ns)
{
	if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) {
		d->n.ignored++;
		return;
	}
	canid_t id = f->can_id & CAN_SFF_MASK;
	if (id == CO_COB_NMT)
		rx_nmt(d, f, now_ns);
	else if (id == CO_COB_SDO_RX + d->p.node)
		rx_sdo(d, f, now_ns);
	else if (id == (d->rpdo_cob & CAN_SFF_MASK))
		rx_rpdo(d, f);
	else if ((d->hb_consumer & 0xffff) && id == CO_COB_HEARTBEAT + (d->hb_consumer >> 16) &&
		 f->len == 1) {
		d->master_hb_ns = now_ns;
		d->n.master_heartbeats++;
	} else
		d->n.ignored++;
}

static bool speed_active(const struct drive_emu *d)
{
	return d->state == CIA402_OPERATION_ENABLED && d->nmt == CO_STATE_OPERATIONAL &&
	       d->mode == CIA402_MODE_PROFILE_VELOCITY;
}

static void ramp(struct drive_emu *d, double dt_s)
{
	if (!speed_active(d)) {
		d->demand_rad_s = 0;
		return;
	}
	double target = (double)d->target_vel * d->p.vel_lsb_rad_s, now = d->demand_rad_s;
	bool faster = fabs(target) > fabs(now) && (now == 0 || (target > 0) == (now > 0));
	uint32_t rate = faster ? d->profile_accel : d->profile_decel;
	if (rate == 0) {
		d->demand_rad_s = target;
		return;
	}
	double step = (double)rate * d->p.vel_lsb_rad_s * dt_s;
	if (fabs(target - now) <= step)
		d->demand_rad_s = target;
	else if (!faster && (target > 0) != (now > 0) && fabs(now) <= step)
		d->demand_rad_s = 0; /* through zero: decelerate to it, accelerate after */
	else
		d->demand_rad_s = now + (target > now ? step : -step);
}

static void send_tpdo(struct drive_emu *d)
{
	uint32_t v[8];
	for (unsigned i = 0; i < d->tpdo_map.n; i++)
		v[i] = read_obj(d, d->tpdo_map.e[i].index, d->tpdo_map.e[i].sub);
	struct can_frame f;
	if (co_pdo_pack(&f, d->tpdo_cob & CAN_SFF_MASK, &d->tpdo_map, v) < 0)
		return;
	emit(d, &f);
	d->n.tpdos++;
}

/* Next due time of a periodic event after it fired at now (no burst after a gap). */
static int64_t next_due(int64_t due, int64_t period_ns, int64_t now_ns)
{
	due += period_ns;
	return due > now_ns ? due : now_ns + period_ns;
}

/* A heartbeat event: the consumed master has been silent past its time. */
static void master_lost(struct drive_emu *d, int64_t now_ns)
{
	d->master_hb_ns = 0;
	d->n.master_losses++;
	bool powered = d->state == CIA402_OPERATION_ENABLED || d->state == CIA402_QUICK_STOP;
	if (!powered || d->abort_option == 0) {
		send_emcy(d, CIA402_EMCY_HEARTBEAT);
		return;
	}
	if (d->abort_option == 1) {
		drive_emu_fault(d, CIA402_EMCY_HEARTBEAT, now_ns);
		return;
	}
	d->state = d->abort_option == 2 ? CIA402_SWITCH_ON_DISABLED : CIA402_QUICK_STOP;
	d->demand_rad_s = 0;
	send_emcy(d, CIA402_EMCY_HEARTBEAT);
}

void drive_emu_tick(struct drive_emu *d, int64_t now_ns, double omega_rad_s)
{
	const int64_t consumer_ns = (int64_t)(d->hb_consumer & 0xffff) * 1000000;
	if (consumer_ns && d->master_hb_ns && now_ns - d->master_hb_ns > consumer_ns)
		master_lost(d, now_ns);
	double dt_s = (double)(now_ns - d->last_tick_ns) * 1e-9;
	d->last_tick_ns = now_ns;
	if (dt_s > 0)
		ramp(d, dt_s);
	double units = nearbyint(omega_rad_s / d->p.vel_lsb_rad_s);
	d->vel_actual = units > INT32_MAX ? INT32_MAX : units < INT32_MIN ? INT32_MIN : (int32_t)units;
	if (d->heartbeat_ms && now_ns >= d->next_heartbeat_ns) {
		send_heartbeat(d);
		d->next_heartbeat_ns = next_due(d->next_heartbeat_ns,
						(int64_t)d->heartbeat_ms * 1000000, now_ns);
	}
	int64_t tpdo_ns = (int64_t)d->tpdo_ms * 1000000;
	if (d->nmt != CO_STATE_OPERATIONAL || (d->tpdo_cob & COB_INVALID) || tpdo_ns == 0) {
		d->next_tpdo_ns = now_ns + tpdo_ns; /* the timer starts when it is eligible */
	} else if (now_ns >= d->next_tpdo_ns) {
		if (!d->silent)
			send_tpdo(d);
		d->next_tpdo_ns = next_due(d->next_tpdo_ns, tpdo_ns, now_ns);
	}
}

double drive_emu_speed_cmd(const struct drive_emu *d)
{
	return d->demand_rad_s;
}

void drive_emu_fault(struct drive_emu *d, uint16_t code, int64_t now_ns)
{
	(void)now_ns;
	d->state = CIA402_FAULT;
	d->error_code = code;
	d->error_reg |= 0x01; /* generic error */
	d->demand_rad_s = 0;
	send_emcy(d, code);
}

void drive_emu_set_silent(struct drive_emu *d, bool silent)
{
	d->silent = silent;
}
