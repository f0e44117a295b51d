/*
 * drive_emu_frames.h - what the drive_emu tests (test_drive_emu,
 * test_drive_emu_sdo, test_drive_emu_402) share: one emulated drive (node
 * NODE, 100 ms heartbeat, 2 ms TPDO) whose frames are captured into out[],
 * and the master's side spoken in raw bytes: SDO requests (raw, expedited
 * download and upload, each checking the response's COB-ID, length and the
 * echoed index and sub-index), NMT commands and RPDO1. No I/O, no clock:
 * the tests pass the time.
 *
 * Invariants: fresh() clears out[] and starts the drive at t = 0 (its
 * boot-up is out[0]); capture keeps at most MAXF frames; sdo_raw(), dl()
 * and ul() fail the test unless exactly one SDO response came back.
 */
#ifndef RTRIG_TESTS_SERVOD_DRIVE_EMU_FRAMES_H
#define RTRIG_TESTS_SERVOD_DRIVE_EMU_FRAMES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <linux/can.h>

#include "drivers/servo/drive_emu.h"

#define MS 1000000LL
#define NODE 5
#define MAXF 4096

/* Every frame the drive sent since the last fresh() or nout = 0. */
extern struct can_frame out[MAXF];
extern size_t nout;

/* Restarts d from its defaults at t = 0 with out[] emptied first. */
void fresh(struct drive_emu *d);
/* Frame i of out[] is (id, len, data). */
void expect(size_t i, canid_t id, uint8_t len, const uint8_t *data);
/* Sends raw SDO bytes to the drive and returns the 8 response bytes. */
const uint8_t *sdo_raw(struct drive_emu *d, const uint8_t req[8]);
uint32_t le32(const uint8_t *p);
/* Download of size bytes: 0, or the abort code. */
uint32_t dl(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size, uint32_t v);
/* Upload: the value (size bytes expected), or the abort code with *aborted. */
uint32_t ul(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size, bool *aborted);
/* Upload that must not abort. */
uint32_t ul_ok(struct drive_emu *d, uint16_t index, uint8_t sub, uint8_t size);
/* NMT command cmd to node (0: all nodes). */
void nmt(struct drive_emu *d, uint8_t cmd, uint8_t node);
/* RPDO1 in the default mapping: controlword, target velocity. */
void rpdo(struct drive_emu *d, uint16_t cw, int32_t vel, int64_t now);

#endif
