/*
 * loadcelld_core.h - loadcelld's logic without I/O: CAN frames in, loadcell
 * records out. Each frame of the layout's COB-ID is decoded (lc_frame),
 * scaled to N and N*m, tared (lc_tare) and judged (over range; silent and
 * frozen, loadcelld_watch) into one struct ch_loadcell_rec; error frames
 * and garbage are counted, bus-off and error-passive flagged (BUS_OFF); tare requests come from SIGUSR1, from the cmd
 * channel's tare_seq, and from tare_at_start.
 *
 * Record contents (c->rec after an event with LCD_EV_RECORD):
 *   h.t_ns          the frame's receive time (a silence record: the time it
 *                   was judged)
 *   wob_n, tob_nm   tared; NaN in the start record (no frame yet)
 *   raw_force/_torque the counts as received (sign-extended)
 *   sample_counter  +1 per accepted frame (0 in the start record)
 *   flags           TARED: offsets from a completed tare are applied;
 *                   TARING: a tare is collecting samples;
 *                   TARE_REJECTED: the latest tare attempt was too noisy
 *                   (the offsets before it are kept), until the next attempt;
 *                   OVER_RANGE: |wob_n| > wob_max_n or |tob_nm| > tob_max_nm;
 *                   STALE: no frame for stale_s, frozen, or no frame yet;
 *                   BUS_OFF: an error frame said bus-off or error-passive,
 *                   until one says restarted or active again, or data
 *                   frames come stale_s after the last such error frame.
 *
 * Invariants
 *  - One record per accepted frame, one at start (STALE, so a restarted
 *    loadcelld never leaves the previous run's last reading looking fresh)
 *    one at the start of each silence and one when the bus's state
 *    (BUS_OFF) changes on an error frame; nothing else publishes.
 *  - Offsets change only when a whole, quiet tare completes (lc_tare);
 *    frames judged frozen are not fed to a running tare (it waits for live
 *    samples), so a frozen sensor cannot tare to its stuck value.
 *  - Over range, silence and freezing are reported once per episode (an
 *    event at the start and one at the end).
 *  - cmd's tare_seq: the first value seen from a writer epoch is the
 *    baseline; every later change is one tare request.
 *  - No allocation, no system call, O(1) per frame.
 */
#ifndef RTRIG_DRIVERS_LOADCELL_LOADCELLD_CORE_H
#define RTRIG_DRIVERS_LOADCELL_LOADCELLD_CORE_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

#include "drivers/loadcell/lc_frame.h"
#include "drivers/loadcell/lc_tare.h"
#include "drivers/loadcell/loadcelld_schema.h"
#include "drivers/loadcell/loadcelld_watch.h"
#include "shm/channels.h"

/* Events (bits) returned by the lcd_core_* calls, for the caller to publish
 * and log. */
enum {
	LCD_EV_RECORD = 1u << 0,       /* c->rec is a new record to publish */
	LCD_EV_FIRST_FRAME = 1u << 1,  /* the first accepted frame */
	LCD_EV_TARE_STARTED = 1u << 2,
	LCD_EV_TARE_DONE = 1u << 3,    /* new offsets in c->tare */
	LCD_EV_TARE_REJECTED = 1u << 4, /* spreads in c->tare.last_std_* */
	LCD_EV_OVER_BEGIN = 1u << 5,
	LCD_EV_OVER_END = 1u << 6,
	LCD_EV_SILENT = 1u << 7,       /* no frame for stale_s */
	LCD_EV_FROZEN = 1u << 8,       /* the same reading for stale_s */
	LCD_EV_LIVE = 1u << 9,         /* a silence or freeze ended */
	LCD_EV_ERROR_FRAME = 1u << 10, /* its CANE_* bits in c->last_error_bits */
	LCD_EV_GARBAGE = 1u << 11,     /* a frame of our COB-ID too short for the layout */
	LCD_EV_CMD_BASELINE = 1u << 12, /* a tare_seq baseline taken (new cmd writer epoch) */
	LCD_EV_BUS_OK = 1u << 13,      /* BUS_OFF cleared: restarted, or data flowing again */
};

struct lcd_counters {
	uint64_t frames;          /* accepted frames (= records from frames) */
	uint64_t short_frames;    /* our COB-ID, shorter than the layout needs */
	uint64_t other_frames;    /* other identifiers that reached the core */
	uint64_t error_frames;    /* error frames of any kind */
	uint64_t bus_off, error_passive; /* error frames with these states */
	uint64_t tares_done, tares_rejected;
	uint64_t over_range_episodes, silent_episodes, frozen_episodes;
};

struct lcd_core {
	struct lc_layout layout;
	struct lc_tare tare;
	struct lcd_watch watch;
	double wob_max_n, tob_max_nm;
	struct ch_loadcell_rec rec; /* the newest record */
	bool tared;                 /* a tare completed at least once */
	bool rejected;              /* the latest attempt was rejected */
	bool over;                  /* inside an over-range episode */
	bool cmd_seen;              /* a tare_seq baseline is held */
	bool bus_bad;               /* BUS_OFF: bus-off or error-passive reported */
	int64_t bus_err_ns;         /* receive time of the last such error frame */
	uint32_t cmd_epoch, cmd_tare_seq;
	uint32_t last_error_bits;
	struct lcd_counters n;
};

/* Sets up from the accepted configuration (its layout already checked) and
 * builds the start record (STALE, NaN values): returns LCD_EV_RECORD, with
 * LCD_EV_TARE_STARTED when tare_at_start. */
unsigned lcd_core_init(struct lcd_core *c, const struct loadcelld_params *p, int64_t now_ns);

/* One received frame (data or error) with its receive time. */
unsigned lcd_core_frame(struct lcd_core *c, const struct can_frame *f, int64_t t_ns);

/* The passage of time: LCD_EV_SILENT | LCD_EV_RECORD once per silence. */
unsigned lcd_core_tick(struct lcd_core *c, int64_t now_ns);

/* An operator's tare request (restarts a running tare). LCD_EV_TARE_STARTED. */
unsigned lcd_core_tare_request(struct lcd_core *c);

/* The newest cmd record's writer epoch and tare_seq: a tare request when
 * tare_seq changed from the baseline of that epoch (LCD_EV_TARE_STARTED);
 * the first record of an epoch gives LCD_EV_CMD_BASELINE. */
unsigned lcd_core_cmd(struct lcd_core *c, uint32_t epoch, uint32_t tare_seq);

/* Forgets the baseline (the cmd reader attached to a new segment). */
void lcd_core_cmd_forget(struct lcd_core *c);

/* The receive filter for the layout: its COB-ID only, no RTR, no 29-bit. */
void lcd_core_filter(const struct lc_layout *l, struct can_filter *f);

#endif
