/*
 * loadcelld_core.c - frames to loadcell records (see loadcelld_core.h).
 */
#include <math.h>
#include <string.h>

#include "drivers/can/can_error.h"
#include "drivers/loadcell/loadcelld_core.h"

unsigned lcd_core_init(struct lcd_core *c, const struct loadcelld_params *p, int64_t now_ns)
{
	memset(c, 0, sizeof *c);
	loadcelld_layout(p, &c->layout);
	struct lc_tare_params tp = {
		.samples = (uint32_t)p->tare_samples,
		.max_std_force_n = p->tare_max_sigma_n,
		.max_std_torque_nm = p->tare_max_sigma_nm,
		.range_force_n = p->wob_max_n,
		.range_torque_nm = p->tob_max_nm,
	};
	lc_tare_init(&c->tare, &tp);
	c->wob_max_n = p->wob_max_n;
	c->tob_max_nm = p->tob_max_nm;
	lcd_watch_init(&c->watch, llround(p->stale_s * 1e9), now_ns);
	c->watch.silent = true; /* no frame yet: stale from the start */
	unsigned ev = LCD_EV_RECORD;
	if (p->tare_at_start)
		ev |= lcd_core_tare_request(c);
	c->rec = (struct ch_loadcell_rec){
		.h.t_ns = now_ns,
		.wob_n = NAN,
		.tob_nm = NAN,
		.flags = CH_LOADCELL_STALE | (c->tare.state == LC_TARE_RUNNING ? CH_LOADCELL_TARING : 0),
	};
	return ev;
}

unsigned lcd_core_tare_request(struct lcd_core *c)
{
	lc_tare_request(&c->tare);
	c->rejected = false;
	return LCD_EV_TARE_STARTED;
}

unsigned lcd_core_cmd(struct lcd_core *c, uint32_t epoch, uint32_t tare_seq)
{
	if (!c->cmd_seen || epoch != c->cmd_epoch) {
		c->cmd_seen = true;
		c->cmd_epoch = epoch;
		c->cmd_tare_seq = tare_seq;
		return LCD_EV_CMD_BASELINE;
	}
	if (tare_seq == c->cmd_tare_seq)
		return 0;
	c->cmd_tare_seq = tare_seq;
	return lcd_core_tare_request(c);
}

void lcd_core_cmd_forget(struct lcd_core *c)
{
	c->cmd_seen = false;
}

void lcd_core_filter(const struct lc_layout *l, struct can_filter *f)
{
	f->can_id = l->cob_id;
	f->can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
}

static uint32_t flags_now(const struct lcd_core *c);

/* Counted; bus-off or error-passive (a safety event: rtloop trips on the
 * flag) and its end are published at once. */
static unsigned error_frame(struct lcd_core *c, const struct can_frame *f, int64_t t_ns)
{
	uint32_t bits = can_error_decode(f);
	c->last_error_bits = bits;
	c->n.error_frames++;
	if (bits & CANE_BUS_OFF)
		c->n.bus_off++;
	if (bits & CANE_ERROR_PASSIVE)
		c->n.error_passive++;
	bool was = c->bus_bad;
	if (bits & (CANE_BUS_OFF | CANE_ERROR_PASSIVE)) {
		c->bus_bad = true;
		c->bus_err_ns = t_ns;
	} else if (bits & (CANE_RESTARTED | CANE_ACTIVE)) {
		c->bus_bad = false;
	}
	if (c->bus_bad == was)
		return LCD_EV_ERROR_FRAME;
	c->rec.h.t_ns = t_ns;
	c->rec.flags = flags_now(c);
	return LCD_EV_ERROR_FRAME | LCD_EV_RECORD | (c->bus_bad ? 0 : LCD_EV_BUS_OK);
}

static uint32_t flags_now(const struct lcd_core *c)
{
	uint32_t fl = 0;
	if (c->tared)
		fl |= CH_LOADCELL_TARED;
	if (c->tare.state == LC_TARE_RUNNING)
		fl |= CH_LOADCELL_TARING;
	if (c->rejected)
		fl |= CH_LOADCELL_TARE_REJECTED;
	if (c->over)
		fl |= CH_LOADCELL_OVER_RANGE;
	if (lcd_watch_stale(&c->watch))
		fl |= CH_LOADCELL_STALE;
	if (c->bus_bad)
		fl |= CH_LOADCELL_BUS_OFF;
	return fl;
}

unsigned lcd_core_frame(struct lcd_core *c, const struct can_frame *f, int64_t t_ns)
{
	if (f->can_id & CAN_ERR_FLAG)
		return error_frame(c, f, t_ns);
	struct lc_reading r;
	switch (lc_decode(&c->layout, f, &r)) {
	case LC_OTHER_ID:
		c->n.other_frames++;
		return 0;
	case LC_TOO_SHORT:
		c->n.short_frames++;
		return LCD_EV_GARBAGE;
	case LC_OK:
		break;
	}
	unsigned ev = LCD_EV_RECORD;
	/* data flowing for a window after the last bus error: the bus is back
	 * (a controller that restarts without saying so) */
	if (c->bus_bad && t_ns - c->bus_err_ns >= c->watch.stale_ns) {
		c->bus_bad = false;
		ev |= LCD_EV_BUS_OK;
	}
	if (c->n.frames++ == 0)
		ev |= LCD_EV_FIRST_FRAME;
	switch (lcd_watch_frame(&c->watch, r.raw_force, r.raw_torque, t_ns)) {
	case LCD_WATCH_BEGAN_FROZEN:
		c->n.frozen_episodes++;
		ev |= LCD_EV_FROZEN;
		break;
	case LCD_WATCH_LIVE:
		ev |= LCD_EV_LIVE;
		break;
	case LCD_WATCH_BEGAN_SILENT:
	case LCD_WATCH_NONE:
		break;
	}

	struct lc_tared out;
	if (c->watch.frozen) {
		/* not a sample: a running tare waits for live ones */
		out.force_n = r.force_n - c->tare.off_force_n;
		out.torque_nm = r.torque_nm - c->tare.off_torque_nm;
		out.over_range = fabs(out.force_n) > c->wob_max_n ||
				 fabs(out.torque_nm) > c->tob_max_nm;
	} else {
		enum lc_tare_state before = c->tare.state;
		lc_tare_sample(&c->tare, r.force_n, r.torque_nm, &out);
		if (before == LC_TARE_RUNNING && c->tare.state == LC_TARE_DONE) {
			c->tared = true;
			c->n.tares_done++;
			ev |= LCD_EV_TARE_DONE;
		} else if (before == LC_TARE_RUNNING && c->tare.state == LC_TARE_REJECTED) {
			c->rejected = true;
			c->n.tares_rejected++;
			ev |= LCD_EV_TARE_REJECTED;
		}
	}
	if (out.over_range && !c->over) {
		c->over = true;
		c->n.over_range_episodes++;
		ev |= LCD_EV_OVER_BEGIN;
	} else if (!out.over_range && c->over) {
		c->over = false;
		ev |= LCD_EV_OVER_END;
	}
	c->rec.h.t_ns = t_ns;
	c->rec.wob_n = out.force_n;
	c->rec.tob_nm = out.torque_nm;
	c->rec.raw_force = r.raw_force;
	c->rec.raw_torque = r.raw_torque;
	c->rec.sample_counter++;
	c->rec.flags = flags_now(c);
	return ev;
}

unsigned lcd_core_tick(struct lcd_core *c, int64_t now_ns)
{
	if (lcd_watch_tick(&c->watch, now_ns) != LCD_WATCH_BEGAN_SILENT)
		return 0;
	c->n.silent_episodes++;
	c->rec.h.t_ns = now_ns;
	c->rec.flags = flags_now(c);
	return LCD_EV_SILENT | LCD_EV_RECORD;
}
