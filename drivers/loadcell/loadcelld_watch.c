/*
 * loadcelld_watch.c - silent and frozen load cell (see loadcelld_watch.h).
 */
#include "drivers/loadcell/loadcelld_watch.h"

void lcd_watch_init(struct lcd_watch *w, int64_t stale_ns, int64_t start_ns)
{
	*w = (struct lcd_watch){ .stale_ns = stale_ns, .last_ns = start_ns };
}

enum lcd_watch_event lcd_watch_frame(struct lcd_watch *w, int32_t raw_force,
				     int32_t raw_torque, int64_t t_ns)
{
	bool was_silent = w->silent;
	w->silent = false;
	if (w->any_frame && raw_force == w->run_force && raw_torque == w->run_torque) {
		w->run_frames++;
	} else {
		w->run_force = raw_force;
		w->run_torque = raw_torque;
		w->run_frames = 1;
		w->run_start_ns = t_ns;
	}
	w->any_frame = true;
	w->last_ns = t_ns;

	bool frozen = w->run_frames >= LCD_FROZEN_MIN_FRAMES &&
		      t_ns - w->run_start_ns >= w->stale_ns;
	if (frozen && !w->frozen) {
		w->frozen = true;
		w->episode_start_ns = w->run_start_ns;
		return LCD_WATCH_BEGAN_FROZEN;
	}
	if (!frozen && (w->frozen || was_silent)) {
		w->frozen = false;
		return LCD_WATCH_LIVE;
	}
	return LCD_WATCH_NONE;
}

enum lcd_watch_event lcd_watch_tick(struct lcd_watch *w, int64_t now_ns)
{
	if (w->silent || now_ns - w->last_ns < w->stale_ns)
		return LCD_WATCH_NONE;
	w->silent = true;
	w->episode_start_ns = w->last_ns;
	return LCD_WATCH_BEGAN_SILENT;
}
