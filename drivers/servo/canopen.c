/*
 * canopen.c - CANopen codecs (see canopen.h).
 */
#include <string.h>

#include "drivers/servo/canopen.h"

static void frame(struct can_frame *f, canid_t id, uint8_t len)
{
	memset(f, 0, sizeof *f);
	f->can_id = id;
	f->len = len;
}

static uint16_t le16(const uint8_t *p)
{
	return (uint16_t)(p[0] | p[1] << 8);
}

static uint32_t le32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put16(uint8_t *p, uint16_t v)
{
	p[0] = (uint8_t)v;
	p[1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *p, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		p[i] = (uint8_t)(v >> (8 * i));
}

unsigned co_node_of(const struct can_frame *f, unsigned base)
{
	if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))
		return 0;
	unsigned id = f->can_id & CAN_SFF_MASK;
	if (id <= base || id > base + 127)
		return 0;
	return id - base;
}

void co_nmt_encode(struct can_frame *f, enum co_nmt_cmd cmd, unsigned node)
{
	frame(f, CO_COB_NMT, 2);
	f->data[0] = (uint8_t)cmd;
	f->data[1] = (uint8_t)node;
}

void co_heartbeat_encode(struct can_frame *f, unsigned node, enum co_nmt_state st)
{
	frame(f, CO_COB_HEARTBEAT + node, 1);
	f->data[0] = (uint8_t)st;
}

int co_heartbeat_decode(const struct can_frame *f, unsigned node, enum co_nmt_state *st)
{
	if (co_node_of(f, CO_COB_HEARTBEAT) != node || f->len != 1)
		return -1;
	uint8_t s = f->data[0] & 0x7F; /* bit 7: toggle of node guarding */
	if (s != CO_STATE_BOOTUP && s != CO_STATE_STOPPED && s != CO_STATE_OPERATIONAL &&
	    s != CO_STATE_PREOP)
		return -1;
	*st = (enum co_nmt_state)s;
	return 0;
}

const char *co_nmt_state_name(enum co_nmt_state st)
{
	switch (st) {
	case CO_STATE_BOOTUP: return "boot-up";
	case CO_STATE_STOPPED: return "stopped";
	case CO_STATE_OPERATIONAL: return "operational";
	case CO_STATE_PREOP: return "pre-operational";
	}
	return "unknown";
}

void co_emcy_encode(struct can_frame *f, unsigned node, const struct co_emcy *e)
{
	frame(f, CO_COB_EMCY + node, 8);
	put16(f->data, e->code);
	f->data[2] = e->reg;
	memcpy(f->data + 3, e->vendor, 5);
}

int co_emcy_decode(const struct can_frame *f, unsigned node, struct co_emcy *e)
{
	if (co_node_of(f, CO_COB_EMCY) != node || f->len != 8)
		return -1;
	e->code = le16(f->data);
	e->reg = f->data[2];
	memcpy(e->vendor, f->data + 3, 5);
	return 0;
}

const char *co_emcy_class(uint16_t code)
{
	switch (code >> 12) {
	case 0x0: return code == 0 ? "error reset or no error" : "generic";
	case 0x1: return "generic";
	case 0x2: return "current";
	case 0x3: return "voltage";
	case 0x4: return "temperature";
	case 0x5: return "device hardware";
	case 0x6: return "device software";
	case 0x7: return "additional modules";
	case 0x8: return "monitoring (communication, protocol, following error)";
	case 0x9: return "external error";
	case 0xF: return "additional functions";
	default: return "device specific";
	}
}

static int sdo_frame(struct can_frame *f, canid_t cob, const struct co_sdo *s)
{
	frame(f, cob, 8);
	put16(f->data + 1, s->index);
	f->data[3] = s->sub;
	uint8_t n = s->size ? s->size : 4;
	switch (s->kind) {
	case CO_SDO_DOWNLOAD_REQ: /* ccs 1, e = 1, s = 1, n = 4 - size */
	case CO_SDO_UPLOAD_RESP:  /* scs 2, same layout */
		if (n > 4)
			return -1;
		f->data[0] = (uint8_t)((s->kind == CO_SDO_DOWNLOAD_REQ ? 0x20 : 0x40) |
				       (4 - n) << 2 | 0x03);
		put32(f->data + 4, n == 4 ? s->value : s->value & ((1u << (8 * n)) - 1u));
		return 0;
	case CO_SDO_DOWNLOAD_RESP: f->data[0] = 0x60; return 0;
	case CO_SDO_UPLOAD_REQ: f->data[0] = 0x40; return 0;
	case CO_SDO_ABORT:
		f->data[0] = 0x80;
		put32(f->data + 4, s->value);
		return 0;
	}
	return -1;
}

int co_sdo_encode_request(struct can_frame *f, unsigned node, const struct co_sdo *s)
{
	if (s->kind != CO_SDO_DOWNLOAD_REQ && s->kind != CO_SDO_UPLOAD_REQ && s->kind != CO_SDO_ABORT)
		return -1;
	return sdo_frame(f, CO_COB_SDO_RX + node, s);
}

int co_sdo_encode_response(struct can_frame *f, unsigned node, const struct co_sdo *s)
{
	if (s->kind != CO_SDO_DOWNLOAD_RESP && s->kind != CO_SDO_UPLOAD_RESP && s->kind != CO_SDO_ABORT)
		return -1;
	return sdo_frame(f, CO_COB_SDO_TX + node, s);
}

static enum co_sdo_verdict sdo_decode(const struct can_frame *f, canid_t cob, unsigned node,
				      int request, struct co_sdo *s)
{
	if (co_node_of(f, cob) != node)
		return CO_SDO_NOT_SDO;
	if (f->len != 8)
		return CO_SDO_BAD_LENGTH;
	memset(s, 0, sizeof *s);
	uint8_t c = f->data[0];
	s->index = le16(f->data + 1);
	s->sub = f->data[3];
	uint32_t v = le32(f->data + 4);
	if (c == 0x80) {
		s->kind = CO_SDO_ABORT;
		s->value = v;
		return CO_SDO_OK;
	}
	unsigned cs = c >> 5;
	if (request && cs == 2 && (c & 0x1F) == 0) {
		s->kind = CO_SDO_UPLOAD_REQ;
		return CO_SDO_OK;
	}
	if (!request && cs == 3 && (c & 0x1F) == 0) {
		s->kind = CO_SDO_DOWNLOAD_RESP;
		return CO_SDO_OK;
	}
	/* expedited transfer with data: request ccs 1, response scs 2 */
	if ((request && cs == 1) || (!request && cs == 2)) {
		if (!(c & 0x02))
			return CO_SDO_UNSUPPORTED; /* segmented */
		s->kind = request ? CO_SDO_DOWNLOAD_REQ : CO_SDO_UPLOAD_RESP;
		uint8_t n = (c & 0x01) ? (uint8_t)(4 - ((c >> 2) & 0x03)) : 4;
		s->size = n;
		s->value = n == 4 ? v : v & ((1u << (8 * n)) - 1u);
		return CO_SDO_OK;
	}
	return CO_SDO_UNSUPPORTED;
}

enum co_sdo_verdict co_sdo_decode_request(const struct can_frame *f, unsigned node, struct co_sdo *s)
{
	return sdo_decode(f, CO_COB_SDO_RX, node, 1, s);
}

enum co_sdo_verdict co_sdo_decode_response(const struct can_frame *f, unsigned node, struct co_sdo *s)
{
	return sdo_decode(f, CO_COB_SDO_TX, node, 0, s);
}

const char *co_abort_text(uint32_t code)
{
	switch (code) {
	case CO_ABORT_TIMEOUT: return "SDO protocol timed out";
	case CO_ABORT_BAD_COMMAND: return "client/server command specifier not valid or unknown";
	case CO_ABORT_WRITE_ONLY: return "attempt to read a write only object";
	case CO_ABORT_READ_ONLY: return "attempt to write a read only object";
	case CO_ABORT_NO_OBJECT: return "object does not exist in the object dictionary";
	case CO_ABORT_PDO_MAPPING: return "object cannot be mapped to the PDO";
	case CO_ABORT_LENGTH: return "data type does not match, length of service parameter does not match";
	case CO_ABORT_NO_SUB: return "sub-index does not exist";
	case CO_ABORT_RANGE: return "invalid value for parameter (download only)";
	case CO_ABORT_GENERAL: return "general error";
	case CO_ABORT_STATE: return "data cannot be transferred or stored because of the present device state";
	}
	return "unknown abort code";
}

uint32_t co_map_word(const struct co_map_entry *e)
{
	return (uint32_t)e->index << 16 | (uint32_t)e->sub << 8 | e->bits;
}

int co_pdo_bytes(const struct co_pdo_map *m)
{
	if (m->n > 8)
		return -1;
	int bits = 0;
	for (unsigned i = 0; i < m->n; i++) {
		if (m->e[i].bits != 8 && m->e[i].bits != 16 && m->e[i].bits != 32)
			return -1;
		bits += m->e[i].bits;
	}
	return bits <= 64 ? bits / 8 : -1;
}

int co_pdo_pack(struct can_frame *f, canid_t cob, const struct co_pdo_map *m,
		const uint32_t *values)
{
	int n = co_pdo_bytes(m);
	if (n < 0)
		return -1;
	frame(f, cob, (uint8_t)n);
	int at = 0;
	for (unsigned i = 0; i < m->n; i++)
		for (int b = 0; b < m->e[i].bits / 8; b++)
			f->data[at++] = (uint8_t)(values[i] >> (8 * b));
	return 0;
}

int co_pdo_unpack(const struct can_frame *f, const struct co_pdo_map *m, uint32_t *values)
{
	int n = co_pdo_bytes(m);
	if (n < 0 || f->len < n)
		return -1;
	int at = 0;
	for (unsigned i = 0; i < m->n; i++) {
		uint32_t v = 0;
		for (int b = 0; b < m->e[i].bits / 8; b++)
			v |= (uint32_t)f->data[at++] << (8 * b);
		values[i] = v;
	}
	return 0;
}
