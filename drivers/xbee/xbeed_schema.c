/*
 * xbeed_schema.c - the [xbeed] schema table and its checks (see
 * xbeed_schema.h).
 */
#include "drivers/xbee/xbeed_schema.h"
#include "drivers/xbee/serial_link.h"
#include "rtloop/cfg_rows.h"

#define ROW_SECTION "xbeed"
#define ROW_STRUCT struct xbeed_params

static const struct cfg_key keys[] = {
	ROW_S(device, "/dev/ttyUSB0", 1,
	      "serial device of the XBee receiver (emulated rig: emulator.xbee_link)"),
	ROW_I(baud, "115200", "bit/s", 1200, 4000000,
	      "line speed (the XBee's BD setting; one termios supports)"),
	ROW_I(api_mode, "2", "", 1, 2, "XBee API mode (AP): 1 unescaped, 2 escaped"),
	ROW_D(no_data_s, "0.05", "s", 0.001, 60,
	      "link_state becomes \"no data\" (the channel stale) after this long without a sample"),
	ROW_D(heartbeat_s, "0.005", "s", 0.001, 1,
	      "heartbeat refresh period of the xbee channel while no frame arrives"),
	ROW_I(capacity, "1024", "records", 2, 1 << 20, "slots of the xbee ring (power of two)"),
	ROW_B(refuse_degraded, "false", "exit (status 2) instead of running without locked memory"),
};

struct cfg_schema xbeed_schema(struct xbeed_params *p)
{
	return ROW_SCHEMA(keys, p);
}

const char *xbeed_params_check(const struct xbeed_params *p)
{
	if (!serial_speed(p->baud))
		return "xbeed.baud: not a speed termios offers (1200, 2400, 4800, 9600, 19200, "
		       "38400, 57600, 115200, 230400, 460800 or 921600)";
	if ((p->capacity & (p->capacity - 1)) != 0)
		return "xbeed.capacity: must be a power of two";
	return NULL;
}
