/*
 * cia402.h - the CiA 402 drive state machine as pure functions: the state
 * a statusword (0x6041) shows, the controlword (0x6040) that takes the drive
 * one transition toward a target state, and the objects of profile velocity
 * mode. Used by servod (master) and by rigsim's emulated drive.
 *
 * Invariants: the decode covers every statusword (an unlisted pattern is
 * CIA402_UNKNOWN, never a guess); fault reset is a rising edge of bit 7, so
 * cia402_next() returns 0x0000 first when the previous controlword already
 * had bit 7 set.
 */
#ifndef RTRIG_DRIVERS_SERVO_CIA402_H
#define RTRIG_DRIVERS_SERVO_CIA402_H

#include <stdint.h>

#define CIA402_OBJ_CONTROLWORD 0x6040
#define CIA402_OBJ_STATUSWORD 0x6041
#define CIA402_OBJ_MODE 0x6060         /* modes of operation, int8 */
#define CIA402_OBJ_MODE_DISPLAY 0x6061
#define CIA402_OBJ_VELOCITY_ACTUAL 0x606C /* int32, drive units */
#define CIA402_OBJ_TARGET_VELOCITY 0x60FF /* int32, drive units */
#define CIA402_OBJ_PROFILE_ACCEL 0x6083 /* uint32 */
#define CIA402_OBJ_PROFILE_DECEL 0x6084
#define CIA402_OBJ_ERROR_CODE 0x603F
#define CIA402_OBJ_ABORT_OPTION 0x6007 /* abort connection option code: 0..3 */
/* EMCY error code of a heartbeat event (CiA 301: life guard or heartbeat) */
#define CIA402_EMCY_HEARTBEAT 0x8130
#define CIA402_MODE_PROFILE_VELOCITY 3

enum cia402_state {
	CIA402_UNKNOWN,
	CIA402_NOT_READY,         /* not ready to switch on */
	CIA402_SWITCH_ON_DISABLED,
	CIA402_READY,             /* ready to switch on */
	CIA402_SWITCHED_ON,
	CIA402_OPERATION_ENABLED,
	CIA402_QUICK_STOP,        /* quick stop active */
	CIA402_FAULT_REACTION,    /* fault reaction active */
	CIA402_FAULT,
};

/* Controlwords (bits 0..3 and 7). */
#define CIA402_CW_SHUTDOWN 0x0006
#define CIA402_CW_SWITCH_ON 0x0007
#define CIA402_CW_ENABLE 0x000F
#define CIA402_CW_DISABLE_VOLTAGE 0x0000
#define CIA402_CW_QUICK_STOP 0x0002
#define CIA402_CW_DISABLE_OPERATION 0x0007
#define CIA402_CW_FAULT_RESET 0x0080

enum cia402_state cia402_decode(uint16_t statusword);
const char *cia402_state_name(enum cia402_state s);

/*
 * The controlword for the next transition from `from` toward `to`
 * (OPERATION_ENABLED, SWITCH_ON_DISABLED or QUICK_STOP), given the last
 * controlword sent. In FAULT the way out is a fault reset (rising edge).
 * Returns the controlword to send; *done = 1 when from == to already.
 */
uint16_t cia402_next(enum cia402_state from, enum cia402_state to, uint16_t last_cw, int *done);

/* The emulated drive's side: the state after it receives controlword cw
 * in state s (transitions 2..16 of CiA 402; faults are raised elsewhere). */
enum cia402_state cia402_apply(enum cia402_state s, uint16_t cw, uint16_t last_cw);
/* The statusword of a state (bits 0..6 pattern; bit 4 voltage enabled when
 * switched on or beyond; bit 9 remote set). */
uint16_t cia402_statusword(enum cia402_state s);

#endif
