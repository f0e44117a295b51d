/*
 * can_error.c - error frame decoding (see can_error.h), after
 * linux/can/error.h: the class is in can_id, details in data[].
 */
#include <linux/can/error.h>
#include <string.h>

#include "drivers/can/can_error.h"

uint32_t can_error_decode(const struct can_frame *f)
{
	if (!(f->can_id & CAN_ERR_FLAG))
		return 0;
	canid_t c = f->can_id & CAN_ERR_MASK;
	uint32_t b = 0;
	if (c & CAN_ERR_BUSOFF)
		b |= CANE_BUS_OFF;
	if (c & CAN_ERR_RESTARTED)
		b |= CANE_RESTARTED;
	if (c & CAN_ERR_TX_TIMEOUT)
		b |= CANE_TX_TIMEOUT;
	if (c & CAN_ERR_ACK)
		b |= CANE_NO_ACK;
	if (c & CAN_ERR_PROT)
		b |= CANE_PROTOCOL;
	if (c & CAN_ERR_TRX)
		b |= CANE_TRANSCEIVER;
	if (c & CAN_ERR_LOSTARB)
		b |= CANE_LOST_ARBITRATION;
	if (c & CAN_ERR_BUSERROR)
		b |= CANE_BUS_ERROR;
	if ((c & CAN_ERR_CRTL) && f->len >= 2) {
		uint8_t d = f->data[1];
		if (d & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))
			b |= CANE_ERROR_PASSIVE;
		if (d & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING))
			b |= CANE_WARNING;
		if (d & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW))
			b |= CANE_RX_OVERFLOW;
		if (d & CAN_ERR_CRTL_ACTIVE)
			b |= CANE_ACTIVE;
	}
	return b;
}

const char *can_error_name(uint32_t bit)
{
	switch (bit) {
	case CANE_BUS_OFF: return "bus-off";
	case CANE_ERROR_PASSIVE: return "error-passive";
	case CANE_WARNING: return "error warning";
	case CANE_RESTARTED: return "controller restarted";
	case CANE_ACTIVE: return "error active again";
	case CANE_RX_OVERFLOW: return "controller buffer overflow";
	case CANE_TX_TIMEOUT: return "transmit timeout";
	case CANE_NO_ACK: return "no acknowledge (alone on the bus?)";
	case CANE_PROTOCOL: return "protocol violation";
	case CANE_TRANSCEIVER: return "transceiver fault";
	case CANE_LOST_ARBITRATION: return "lost arbitration";
	case CANE_BUS_ERROR: return "bus error";
	}
	return "?";
}

void can_error_frame(struct can_frame *f, uint32_t bits)
{
	memset(f, 0, sizeof *f);
	f->can_id = CAN_ERR_FLAG;
	f->len = CAN_ERR_DLC;
	if (bits & CANE_BUS_OFF)
		f->can_id |= CAN_ERR_BUSOFF;
	if (bits & CANE_RESTARTED)
		f->can_id |= CAN_ERR_RESTARTED;
	if (bits & CANE_TX_TIMEOUT)
		f->can_id |= CAN_ERR_TX_TIMEOUT;
	if (bits & CANE_NO_ACK)
		f->can_id |= CAN_ERR_ACK;
	if (bits & CANE_PROTOCOL)
		f->can_id |= CAN_ERR_PROT;
	if (bits & CANE_TRANSCEIVER)
		f->can_id |= CAN_ERR_TRX;
	if (bits & CANE_LOST_ARBITRATION)
		f->can_id |= CAN_ERR_LOSTARB;
	if (bits & CANE_BUS_ERROR)
		f->can_id |= CAN_ERR_BUSERROR;
	if (bits & (CANE_ERROR_PASSIVE | CANE_WARNING | CANE_RX_OVERFLOW | CANE_ACTIVE)) {
		f->can_id |= CAN_ERR_CRTL;
		if (bits & CANE_ERROR_PASSIVE)
			f->data[1] |= CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE;
		if (bits & CANE_WARNING)
			f->data[1] |= CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING;
		if (bits & CANE_RX_OVERFLOW)
			f->data[1] |= CAN_ERR_CRTL_RX_OVERFLOW;
		if (bits & CANE_ACTIVE)
			f->data[1] |= CAN_ERR_CRTL_ACTIVE;
	}
}
