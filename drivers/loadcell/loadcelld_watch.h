/*
 * loadcelld_watch.h - is the load cell alive? Two judgements on the
 * stream of decoded frames, pure (times are passed in, CLOCK_MONOTONIC ns):
 *
 *  - silent: no frame for stale_ns. Judged by lcd_watch_tick() at any time
 *    from the last frame's receive time (or the start, before any frame).
 *  - frozen: frames keep coming but carry the same reading. Exactly: the
 *    raw force AND raw torque counts of consecutive frames are identical,
 *    the run of identical frames holds at least LCD_FROZEN_MIN_FRAMES frames
 *    and spans at least stale_ns from its first frame's receive time to the
 *    current one's. A live strain-gauge bridge read at mN / uN*m resolution
 *    shows ADC and thermal noise of several counts on every sample, so it
 *    never repeats both values exactly for stale_s (10 frames at the
 *    defaults); the emulator's "frozen load cell" fault repeats its last
 *    frame byte for byte. The first frame whose reading differs ends the
 *    run (and the frozen state) at once.
 *
 * Invariants: O(1) per frame, no allocation; a silent or frozen episode is
 * reported once, at its start (LCD_WATCH_BEGAN_*), and once at its end
 * (LCD_WATCH_LIVE), so the caller logs each transition once.
 */
#ifndef RTRIG_DRIVERS_LOADCELL_LOADCELLD_WATCH_H
#define RTRIG_DRIVERS_LOADCELL_LOADCELLD_WATCH_H

#include <stdbool.h>
#include <stdint.h>

#define LCD_FROZEN_MIN_FRAMES 3u

enum lcd_watch_event {
	LCD_WATCH_NONE = 0,
	LCD_WATCH_BEGAN_SILENT = 1, /* no frame for stale_ns */
	LCD_WATCH_BEGAN_FROZEN = 2, /* the same reading for stale_ns */
	LCD_WATCH_LIVE = 3,         /* a silent or frozen episode ended */
};

struct lcd_watch {
	int64_t stale_ns;
	int64_t last_ns;        /* last frame's receive time (start before any) */
	bool any_frame;
	bool silent, frozen;    /* the current judgement */
	int32_t run_force, run_torque; /* the reading of the current run */
	uint32_t run_frames;    /* frames in the run of identical readings */
	int64_t run_start_ns;   /* receive time of the run's first frame */
	int64_t episode_start_ns; /* when the current silent/frozen episode began */
};

void lcd_watch_init(struct lcd_watch *w, int64_t stale_ns, int64_t start_ns);

/* One decoded frame received at t_ns. Returns LCD_WATCH_BEGAN_FROZEN,
 * LCD_WATCH_LIVE (after silence or freezing) or LCD_WATCH_NONE. */
enum lcd_watch_event lcd_watch_frame(struct lcd_watch *w, int32_t raw_force,
				     int32_t raw_torque, int64_t t_ns);

/* The passage of time. Returns LCD_WATCH_BEGAN_SILENT once per silence. */
enum lcd_watch_event lcd_watch_tick(struct lcd_watch *w, int64_t now_ns);

/* Silent or frozen: the readings must not be trusted. */
static inline bool lcd_watch_stale(const struct lcd_watch *w)
{
	return w->silent || w->frozen;
}

#endif
