/*
 * servod_boot.h - the drive's start-up configuration as a list of expedited
 * SDO transfers, in the order servod runs them (pure):
 *   0x1017      producer heartbeat time = heartbeat_ms
 *   RPDO1       0x1400.1 not valid, 0x1600.0 = 0, 0x1600.1 = 0x6040 (16),
 *               0x1600.2 = 0x60FF (32), 0x1600.0 = 2, 0x1400.1 valid
 *   TPDO1       0x1800.1 not valid, 0x1A00.0 = 0, 0x1A00.1 = 0x6041 (16),
 *               0x1A00.2 = 0x606C (32), 0x1A00.0 = 2, 0x1800.2 = 255,
 *               0x1800.5 = tpdo_ms, 0x1800.1 valid
 *   0x60FF = 0  (no speed left over from a previous run), 0x6060 = 3
 *   0x603F      error code uploaded (a drive found in fault says why)
 *   0x6041      statusword uploaded (the 402 state before the PDOs run)
 *
 * Invariant: the RPDO1 / TPDO1 mappings listed here are the ones servod
 * packs and unpacks (servod_boot_rpdo_map / servod_boot_tpdo_map).
 */
#ifndef RTRIG_DRIVERS_SERVO_SERVOD_BOOT_H
#define RTRIG_DRIVERS_SERVO_SERVOD_BOOT_H

#include <stddef.h>
#include <stdint.h>

#include "drivers/servo/canopen.h"

#define SERVOD_BOOT_MAX 24

struct servod_boot_step {
	struct co_sdo sdo;
	const char *what; /* e.g. "RPDO1 mapping entry 1 (controlword)" */
};

/* Fills out; returns the number of steps. */
size_t servod_boot_list(unsigned node, uint16_t heartbeat_ms, uint16_t tpdo_ms,
			unsigned master_node, uint16_t consumer_ms,
			struct servod_boot_step out[SERVOD_BOOT_MAX]);

extern const struct co_pdo_map servod_boot_rpdo_map; /* controlword, target velocity */
extern const struct co_pdo_map servod_boot_tpdo_map; /* statusword, velocity actual */

#endif
