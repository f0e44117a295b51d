/*
 * servod_boot.c - the start-up SDO list (see servod_boot.h).
 */
#include "drivers/servo/cia402.h"
#include "drivers/servo/servod_boot.h"

#define NOT_VALID 0x80000000u

const struct co_pdo_map servod_boot_rpdo_map = {
	.n = 2, .e = { { CIA402_OBJ_CONTROLWORD, 0, 16 }, { CIA402_OBJ_TARGET_VELOCITY, 0, 32 } }
};
const struct co_pdo_map servod_boot_tpdo_map = {
	.n = 2, .e = { { CIA402_OBJ_STATUSWORD, 0, 16 }, { CIA402_OBJ_VELOCITY_ACTUAL, 0, 32 } }
};

static void put(struct servod_boot_step *out, size_t *n, uint16_t index, uint8_t sub,
		uint8_t size, uint32_t value, const char *what)
{
	out[(*n)++] = (struct servod_boot_step){
		.sdo = { .kind = CO_SDO_DOWNLOAD_REQ, .index = index, .sub = sub, .size = size,
			 .value = value },
		.what = what,
	};
}

static void map(struct servod_boot_step *out, size_t *n, uint16_t comm, uint16_t mapidx,
		uint32_t cob, const struct co_pdo_map *m, const char *const what[4])
{
	put(out, n, comm, 1, 4, NOT_VALID | cob, what[0]);
	put(out, n, mapidx, 0, 1, 0, what[1]);
	put(out, n, mapidx, 1, 4, co_map_word(&m->e[0]), what[2]);
	put(out, n, mapidx, 2, 4, co_map_word(&m->e[1]), what[3]);
	put(out, n, mapidx, 0, 1, m->n, what[1]);
}

size_t servod_boot_list(unsigned node, uint16_t heartbeat_ms, uint16_t tpdo_ms,
			unsigned master_node, uint16_t consumer_ms,
			struct servod_boot_step out[SERVOD_BOOT_MAX])
{
	static const char *const rpdo[4] = { "RPDO1 COB-ID (0x1400.1) made not valid",
					     "RPDO1 mapping count (0x1600.0)",
					     "RPDO1 mapping entry 1: controlword (0x1600.1)",
					     "RPDO1 mapping entry 2: target velocity (0x1600.2)" };
	static const char *const tpdo[4] = { "TPDO1 COB-ID (0x1800.1) made not valid",
					     "TPDO1 mapping count (0x1A00.0)",
					     "TPDO1 mapping entry 1: statusword (0x1A00.1)",
					     "TPDO1 mapping entry 2: velocity actual (0x1A00.2)" };
	size_t n = 0;
	put(out, &n, 0x1017, 0, 2, heartbeat_ms, "producer heartbeat time (0x1017)");
	if (consumer_ms) {
		put(out, &n, CIA402_OBJ_ABORT_OPTION, 0, 2, 1,
		    "abort connection option: fault (0x6007 = 1)");
		put(out, &n, 0x1016, 1, 4, (uint32_t)(master_node & 0x7f) << 16 | consumer_ms,
		    "consumer heartbeat time of servod's heartbeat (0x1016.1)");
	}
	map(out, &n, 0x1400, 0x1600, CO_COB_RPDO(1) + node, &servod_boot_rpdo_map, rpdo);
	put(out, &n, 0x1400, 1, 4, CO_COB_RPDO(1) + node, "RPDO1 COB-ID (0x1400.1) made valid");
	map(out, &n, 0x1800, 0x1A00, CO_COB_TPDO(1) + node, &servod_boot_tpdo_map, tpdo);
	put(out, &n, 0x1800, 2, 1, 255, "TPDO1 transmission type 255 (0x1800.2)");
	put(out, &n, 0x1800, 5, 2, tpdo_ms, "TPDO1 event timer (0x1800.5)");
	put(out, &n, 0x1800, 1, 4, CO_COB_TPDO(1) + node, "TPDO1 COB-ID (0x1800.1) made valid");
	put(out, &n, CIA402_OBJ_TARGET_VELOCITY, 0, 4, 0, "target velocity 0 (0x60FF)");
	put(out, &n, CIA402_OBJ_MODE, 0, 1, CIA402_MODE_PROFILE_VELOCITY,
	    "modes of operation: profile velocity (0x6060 = 3)");
	out[n++] = (struct servod_boot_step){
		.sdo = { .kind = CO_SDO_UPLOAD_REQ, .index = CIA402_OBJ_ERROR_CODE },
		.what = "error code (0x603F)",
	};
	out[n++] = (struct servod_boot_step){
		.sdo = { .kind = CO_SDO_UPLOAD_REQ, .index = CIA402_OBJ_STATUSWORD },
		.what = "statusword (0x6041)",
	};
	return n;
}
