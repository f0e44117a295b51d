/*
 * canopen.h - CANopen (CiA 301) frames as pure codecs, bytes in, structs out:
 * NMT commands, heartbeat, EMCY, expedited SDO (download, upload, abort),
 * and PDO packing by a mapping, on Linux's struct can_frame. No I/O.
 *
 * COB-IDs of the predefined connection set, for node n (1..127):
 *   NMT 0x000, EMCY 0x080+n, TPDO1..4 0x180/0x280/0x380/0x480+n,
 *   RPDO1..4 0x200/0x300/0x400/0x500+n, SDO server->client 0x580+n,
 *   SDO client->server 0x600+n, heartbeat 0x700+n.
 *
 * Invariants: every decoder checks the identifier, the length and the
 * command specifier before reading a field, and returns a verdict instead
 * of guessing; multi-byte fields are little-endian, as CANopen specifies.
 */
#ifndef RTRIG_DRIVERS_SERVO_CANOPEN_H
#define RTRIG_DRIVERS_SERVO_CANOPEN_H

#include <linux/can.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define CO_COB_NMT 0x000u
#define CO_COB_EMCY 0x080u
#define CO_COB_TPDO(k) (0x080u + 0x100u * (unsigned)(k)) /* k = 1..4 */
#define CO_COB_RPDO(k) (0x100u + 0x100u * (unsigned)(k))
#define CO_COB_SDO_TX 0x580u /* server (drive) -> client */
#define CO_COB_SDO_RX 0x600u /* client -> server (drive) */
#define CO_COB_HEARTBEAT 0x700u

enum co_nmt_cmd {
	CO_NMT_START = 0x01,
	CO_NMT_STOP = 0x02,
	CO_NMT_PREOP = 0x80,
	CO_NMT_RESET_NODE = 0x81,
	CO_NMT_RESET_COMM = 0x82,
};

enum co_nmt_state {
	CO_STATE_BOOTUP = 0x00,
	CO_STATE_STOPPED = 0x04,
	CO_STATE_OPERATIONAL = 0x05,
	CO_STATE_PREOP = 0x7F,
};

/* The node id of a frame's COB-ID for a function base, or 0 if not it. */
unsigned co_node_of(const struct can_frame *f, unsigned base);

void co_nmt_encode(struct can_frame *f, enum co_nmt_cmd cmd, unsigned node);
void co_heartbeat_encode(struct can_frame *f, unsigned node, enum co_nmt_state st);
/* 0 with *st, or -1 (not a heartbeat of node, wrong length or state). */
int co_heartbeat_decode(const struct can_frame *f, unsigned node, enum co_nmt_state *st);
const char *co_nmt_state_name(enum co_nmt_state st);

struct co_emcy {
	uint16_t code;      /* CiA 301 error code, 0x0000 = error reset / no error */
	uint8_t reg;        /* error register (0x1001) */
	uint8_t vendor[5];
};
void co_emcy_encode(struct can_frame *f, unsigned node, const struct co_emcy *e);
int co_emcy_decode(const struct can_frame *f, unsigned node, struct co_emcy *e);
/* Class of an error code, e.g. "current", "voltage", "temperature". */
const char *co_emcy_class(uint16_t code);

/* Expedited SDO. */
enum co_sdo_kind {
	CO_SDO_DOWNLOAD_REQ,  /* client writes a value */
	CO_SDO_DOWNLOAD_RESP, /* server confirms */
	CO_SDO_UPLOAD_REQ,    /* client asks for a value */
	CO_SDO_UPLOAD_RESP,   /* server answers (expedited) */
	CO_SDO_ABORT,         /* either side aborts */
};

struct co_sdo {
	enum co_sdo_kind kind;
	uint16_t index;
	uint8_t sub;
	uint8_t size;   /* data bytes 1..4 (0: not indicated, 4 assumed) */
	uint32_t value; /* data, or the abort code */
};

/* Request from the client to node (0x600 + node). size 1..4 for a download. */
int co_sdo_encode_request(struct can_frame *f, unsigned node, const struct co_sdo *s);
/* Server's side (the emulated drive): response to the client (0x580 + node). */
int co_sdo_encode_response(struct can_frame *f, unsigned node, const struct co_sdo *s);

enum co_sdo_verdict {
	CO_SDO_OK,
	CO_SDO_NOT_SDO,        /* another COB-ID */
	CO_SDO_BAD_LENGTH,     /* not 8 bytes */
	CO_SDO_UNSUPPORTED,    /* segmented or block transfer, unknown specifier */
};
/* Decodes a frame sent to (request) or by (response) node. */
enum co_sdo_verdict co_sdo_decode_request(const struct can_frame *f, unsigned node, struct co_sdo *s);
enum co_sdo_verdict co_sdo_decode_response(const struct can_frame *f, unsigned node, struct co_sdo *s);

/* CiA 301 abort codes used here, and their text ("unknown abort code" else). */
#define CO_ABORT_TIMEOUT 0x05040000u
#define CO_ABORT_BAD_COMMAND 0x05040001u
#define CO_ABORT_WRITE_ONLY 0x06010001u
#define CO_ABORT_READ_ONLY 0x06010002u
#define CO_ABORT_NO_OBJECT 0x06020000u
#define CO_ABORT_PDO_MAPPING 0x06040041u
#define CO_ABORT_LENGTH 0x06070010u
#define CO_ABORT_NO_SUB 0x06090011u
#define CO_ABORT_RANGE 0x06090030u
#define CO_ABORT_GENERAL 0x08000000u
#define CO_ABORT_STATE 0x08000022u
const char *co_abort_text(uint32_t code);

/* A PDO mapping: up to 8 entries (index, sub, bits 8/16/32), 64 bits total. */
struct co_map_entry {
	uint16_t index;
	uint8_t sub;
	uint8_t bits;
};
struct co_pdo_map {
	uint8_t n;
	struct co_map_entry e[8];
};

/* The 0x1600/0x1A00 sub-entry value 0xIIIISSBB of an entry. */
uint32_t co_map_word(const struct co_map_entry *e);
/* Bytes of a mapping, or -1 if an entry is not 8/16/32 bits or it passes 64. */
int co_pdo_bytes(const struct co_pdo_map *m);
/* Packs values[i] (low bits used) into a frame; 0, or -1 on a bad mapping. */
int co_pdo_pack(struct can_frame *f, canid_t cob, const struct co_pdo_map *m,
		const uint32_t *values);
/* Unpacks (sign-less) values; 0, or -1 if the frame is shorter than the map. */
int co_pdo_unpack(const struct can_frame *f, const struct co_pdo_map *m, uint32_t *values);

#endif
