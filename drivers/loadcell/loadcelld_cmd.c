/*
 * loadcelld_cmd.c - the cmd channel's reader, attached when it can be (see
 * loadcelld_cmd.h).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "drivers/loadcell/loadcelld_cmd.h"

void lcd_cmd_init(struct lcd_cmd *c, const char *instance)
{
	memset(c, 0, sizeof *c);
	c->instance = instance;
}

int lcd_cmd_poll(struct lcd_cmd *c, int64_t now_ns, struct ch_cmd_rec *out,
		 enum lcd_cmd_event *ev)
{
	*ev = LCD_CMD_NONE;
	if (now_ns >= c->next_check_ns) {
		c->next_check_ns = now_ns + (int64_t)LCD_CMD_RETRY_MS * 1000000;
		if (c->r && bus_reader_replaced(c->r)) {
			bus_reader_close(c->r);
			c->r = NULL;
		}
		if (!c->r) {
			c->r = bus_reader_open(c->instance, CH_CMD, CH_TYPE_CMD,
					       sizeof(struct ch_cmd_rec), BUS_FROM_HEAD);
			if (c->r) {
				c->refused_said = false;
				*ev = LCD_CMD_ATTACHED;
			} else if (errno != ENOENT && errno != EAGAIN && !c->refused_said) {
				c->refused_said = true;
				snprintf(c->err, sizeof c->err, "%s", bus_errmsg());
				*ev = LCD_CMD_REFUSED;
			}
		}
	}
	return c->r ? bus_reader_latest(c->r, out) : 0;
}

void lcd_cmd_close(struct lcd_cmd *c)
{
	if (c->r)
		bus_reader_close(c->r);
	c->r = NULL;
}
