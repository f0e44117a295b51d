/*
 * cia402.c - the CiA 402 state machine (see cia402.h).
 */
#include "drivers/servo/cia402.h"

enum cia402_state cia402_decode(uint16_t sw)
{
	if ((sw & 0x4F) == 0x00)
		return CIA402_NOT_READY;
	if ((sw & 0x4F) == 0x40)
		return CIA402_SWITCH_ON_DISABLED;
	if ((sw & 0x6F) == 0x21)
		return CIA402_READY;
	if ((sw & 0x6F) == 0x23)
		return CIA402_SWITCHED_ON;
	if ((sw & 0x6F) == 0x27)
		return CIA402_OPERATION_ENABLED;
	if ((sw & 0x6F) == 0x07)
		return CIA402_QUICK_STOP;
	if ((sw & 0x4F) == 0x0F)
		return CIA402_FAULT_REACTION;
	if ((sw & 0x4F) == 0x08)
		return CIA402_FAULT;
	return CIA402_UNKNOWN;
}

const char *cia402_state_name(enum cia402_state s)
{
	switch (s) {
	case CIA402_NOT_READY: return "not ready to switch on";
	case CIA402_SWITCH_ON_DISABLED: return "switch on disabled";
	case CIA402_READY: return "ready to switch on";
	case CIA402_SWITCHED_ON: return "switched on";
	case CIA402_OPERATION_ENABLED: return "operation enabled";
	case CIA402_QUICK_STOP: return "quick stop active";
	case CIA402_FAULT_REACTION: return "fault reaction active";
	case CIA402_FAULT: return "fault";
	case CIA402_UNKNOWN: break;
	}
	return "unknown";
}

uint16_t cia402_next(enum cia402_state from, enum cia402_state to, uint16_t last_cw, int *done)
{
	*done = from == to;
	if (*done)
		return last_cw & (uint16_t)~CIA402_CW_FAULT_RESET;
	switch (from) {
	case CIA402_FAULT:
		/* rising edge of bit 7: clear it first if it was left set */
		return (last_cw & CIA402_CW_FAULT_RESET) ? 0x0000 : CIA402_CW_FAULT_RESET;
	case CIA402_FAULT_REACTION:
	case CIA402_NOT_READY:
	case CIA402_UNKNOWN:
		return CIA402_CW_DISABLE_VOLTAGE; /* wait: the drive moves by itself */
	case CIA402_SWITCH_ON_DISABLED:
		return to == CIA402_OPERATION_ENABLED ? CIA402_CW_SHUTDOWN : CIA402_CW_DISABLE_VOLTAGE;
	case CIA402_READY:
		return to == CIA402_OPERATION_ENABLED ? CIA402_CW_SWITCH_ON : CIA402_CW_DISABLE_VOLTAGE;
	case CIA402_SWITCHED_ON:
		return to == CIA402_OPERATION_ENABLED ? CIA402_CW_ENABLE : CIA402_CW_DISABLE_VOLTAGE;
	case CIA402_OPERATION_ENABLED:
		return to == CIA402_QUICK_STOP ? CIA402_CW_QUICK_STOP : CIA402_CW_DISABLE_VOLTAGE;
	case CIA402_QUICK_STOP:
		return CIA402_CW_DISABLE_VOLTAGE; /* transition 12 */
	}
	return CIA402_CW_DISABLE_VOLTAGE;
}

enum cia402_state cia402_apply(enum cia402_state s, uint16_t cw, uint16_t last_cw)
{
	int fault_reset_edge = (cw & 0x80) && !(last_cw & 0x80);
	unsigned c = cw & 0x0F;
	int disable_voltage = !(cw & 0x02);
	int quick_stop = (cw & 0x06) == 0x02;
	switch (s) {
	case CIA402_FAULT:
		return fault_reset_edge ? CIA402_SWITCH_ON_DISABLED : s; /* 15 */
	case CIA402_SWITCH_ON_DISABLED:
		return (c & 0x07) == 0x06 ? CIA402_READY : s; /* 2 */
	case CIA402_READY:
		if (disable_voltage || quick_stop)
			return CIA402_SWITCH_ON_DISABLED; /* 7 */
		if ((c & 0x07) == 0x07)
			return c == 0x0F ? CIA402_OPERATION_ENABLED : CIA402_SWITCHED_ON; /* 3 (+4) */
		return s;
	case CIA402_SWITCHED_ON:
		if (disable_voltage || quick_stop)
			return CIA402_SWITCH_ON_DISABLED; /* 10 */
		if ((c & 0x07) == 0x06)
			return CIA402_READY; /* 6 */
		if (c == 0x0F)
			return CIA402_OPERATION_ENABLED; /* 4 */
		return s;
	case CIA402_OPERATION_ENABLED:
		if (disable_voltage)
			return CIA402_SWITCH_ON_DISABLED; /* 9 */
		if (quick_stop)
			return CIA402_QUICK_STOP; /* 11 */
		if ((c & 0x07) == 0x06)
			return CIA402_READY; /* 8 */
		if (c == 0x07)
			return CIA402_SWITCHED_ON; /* 5 */
		return s;
	case CIA402_QUICK_STOP:
		if (disable_voltage)
			return CIA402_SWITCH_ON_DISABLED; /* 12 */
		if (c == 0x0F)
			return CIA402_OPERATION_ENABLED; /* 16 */
		return s;
	case CIA402_NOT_READY:
		return CIA402_SWITCH_ON_DISABLED; /* 1: after self-test */
	case CIA402_FAULT_REACTION:
		return CIA402_FAULT; /* 14 */
	case CIA402_UNKNOWN:
		break;
	}
	return s;
}

uint16_t cia402_statusword(enum cia402_state s)
{
	uint16_t remote = 1u << 9;
	switch (s) {
	case CIA402_NOT_READY: return remote | 0x00;
	case CIA402_SWITCH_ON_DISABLED: return remote | 0x40;
	case CIA402_READY: return remote | 0x21 | 0x10;
	case CIA402_SWITCHED_ON: return remote | 0x23 | 0x10;
	case CIA402_OPERATION_ENABLED: return remote | 0x27 | 0x10;
	case CIA402_QUICK_STOP: return remote | 0x07 | 0x10;
	case CIA402_FAULT_REACTION: return remote | 0x0F | 0x10;
	case CIA402_FAULT: return remote | 0x08;
	case CIA402_UNKNOWN: break;
	}
	return 0xFFFF;
}
