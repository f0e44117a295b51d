/*
 * can_error.h - SocketCAN error frames (CAN_ERR_FLAG set) decoded into the
 * states a driver must act on: bus-off and error-passive are safety events,
 * warnings and restarts are reported. Pure; the same decoding serves the
 * kernel's frames and the ones the emulator's hub injects.
 */
#ifndef RTRIG_DRIVERS_CAN_ERROR_H
#define RTRIG_DRIVERS_CAN_ERROR_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

enum {
	CANE_BUS_OFF = 1u << 0,
	CANE_ERROR_PASSIVE = 1u << 1, /* RX or TX error passive */
	CANE_WARNING = 1u << 2,       /* RX or TX warning level */
	CANE_RESTARTED = 1u << 3,     /* controller restarted (bus-off recovery) */
	CANE_ACTIVE = 1u << 4,        /* back to error active */
	CANE_RX_OVERFLOW = 1u << 5,
	CANE_TX_TIMEOUT = 1u << 6,
	CANE_NO_ACK = 1u << 7,        /* nobody acknowledged: alone on the bus */
	CANE_PROTOCOL = 1u << 8,      /* bit, form, stuff errors */
	CANE_TRANSCEIVER = 1u << 9,
	CANE_LOST_ARBITRATION = 1u << 10,
	CANE_BUS_ERROR = 1u << 11,
};

/* The CANE_* bits of an error frame (0 for a data frame). */
uint32_t can_error_decode(const struct can_frame *f);
/* Safety events: bus-off or error-passive. */
static inline bool can_error_is_safety(uint32_t bits)
{
	return (bits & (CANE_BUS_OFF | CANE_ERROR_PASSIVE)) != 0;
}
/* A name for one bit ("bus-off", ...). */
const char *can_error_name(uint32_t bit);

/* An error frame with these bits (what the kernel would send), for the
 * emulator's fault injection. */
void can_error_frame(struct can_frame *f, uint32_t bits);

#endif
