/*
 * loadcelld_cmd.h - loadcelld's view of rtloop's `cmd` channel, for the
 * operator's tare requests (tare_seq): attached when it appears, retried
 * every LCD_CMD_RETRY_MS while it does not exist, and reattached when
 * rtloop replaces the segment. loadcelld runs without it (rtloop may start
 * later or not at all: SIGUSR1 still tares).
 *
 * Invariants: the reader is read-only (the bus's rules); a layout mismatch
 * (a cmd record of another version) is reported once per attempt run and
 * retried like an absent channel; lcd_cmd_poll() makes a system call at
 * most every LCD_CMD_RETRY_MS (attach, or the replacement check), otherwise
 * only memory reads.
 */
#ifndef RTRIG_DRIVERS_LOADCELL_LOADCELLD_CMD_H
#define RTRIG_DRIVERS_LOADCELL_LOADCELLD_CMD_H

#include <stdbool.h>
#include <stdint.h>

#include "shm/bus.h"
#include "shm/channels.h"

#define LCD_CMD_RETRY_MS 200

enum lcd_cmd_event {
	LCD_CMD_NONE,
	LCD_CMD_ATTACHED, /* the reader is attached (first time or again) */
	LCD_CMD_REFUSED,  /* the segment exists but was refused (err says why) */
};

struct lcd_cmd {
	const char *instance;
	struct bus_reader *r;
	int64_t next_check_ns;
	bool refused_said;
	char err[256];
};

void lcd_cmd_init(struct lcd_cmd *c, const char *instance);

/* Attaches or checks for replacement when due, then copies the newest cmd
 * record into *out: 1 with a record, 0 without. *ev tells what changed. */
int lcd_cmd_poll(struct lcd_cmd *c, int64_t now_ns, struct ch_cmd_rec *out,
		 enum lcd_cmd_event *ev);

void lcd_cmd_close(struct lcd_cmd *c);

#endif
