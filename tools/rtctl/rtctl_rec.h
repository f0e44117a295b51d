/*
 * rtctl_rec.h - the recorder behind `rtctl record`, `run --record` and
 * `sweep --record`: every record of the chosen channels, from the moment
 * it starts, merged on the monotonic time base into one CSV file.
 *
 * Format (one header, a row per record, long and sparse): columns t_s
 * (seconds since the recording started, CLOCK_MONOTONIC: the records' own
 * t_ns), channel, seq, epoch, then every field of every recorded channel
 * as CHANNEL.FIELD with its SI unit suffix; a row fills its own channel's
 * columns and leaves the others empty. Lines starting with '#' are notes:
 * records lost to lapping, gaps (no record for longer than the channel's
 * staleness window), heartbeat stale/fresh, writer death and restarts
 * (epoch), the file falling behind the disk, and at the end the count per
 * channel, the most records that waited to be formatted after a poll (the
 * hold time's, or more when the CPU fell behind) and the most bytes that
 * waited for the disk. Notes go to stderr too.
 *
 * Invariants
 *  - The caller polls often enough (every few ms): records are drained from
 *    the rings at every poll, so only a poll late by a ring's capacity loses
 *    records, and every loss is counted exactly and noted.
 *  - Draining never waits for writing: one poll spends at most
 *    RTCTL_REC_EMIT_BUDGET_S formatting rows (checked every RTCTL_REC_BATCH
 *    rows); a backlog (a CPU shared with a 10 kHz loop) stays in the
 *    queues, which grow, and is formatted by the following polls and at
 *    close. The file is written by the spool's thread (rtctl_spool.h): a
 *    write() that blocks holds up the file, never a poll; its bytes wait
 *    in memory, noted at 64 MiB and each doubling.
 *  - Rows leave in time order: a record waits RTCTL_REC_HOLD_S after its
 *    time stamp for the slower channels' records of the same moment; a
 *    record published later than that is still written (its note says so).
 *  - Nothing is written to the bus.
 */
#ifndef RTRIG_TOOLS_RTCTL_RTCTL_REC_H
#define RTRIG_TOOLS_RTCTL_RTCTL_REC_H

#include "tools/rtctl/rtctl.h"

#define RTCTL_REC_HOLD_S 0.25
#define RTCTL_REC_EMIT_BUDGET_S 0.02
#define RTCTL_REC_BATCH 64
#define RTCTL_REC_ALL 0u /* channel mask: every channel present */

struct rtctl_rec;

/* Parses "xbee,servo,..." into a mask of (1u << enum rtctl_ch). 0 with
 * *mask, or -1 naming the bad channel on stderr. */
int rtctl_rec_parse_channels(const char *list, unsigned *mask);

/* Opens the channels and the file, writes the header. NULL after printing
 * the reason (a chosen channel missing, the file not writable). */
struct rtctl_rec *rtctl_rec_open(const struct rtctl *x, const char *path, unsigned mask);

/* Drains every ring, notes losses and gaps, writes the rows that are due.
 * 0, or -1 on a write error (printed). */
int rtctl_rec_poll(struct rtctl_rec *r);

/* Records drained and not yet written (the backlog). */
size_t rtctl_rec_backlog(const struct rtctl_rec *r);

/* Sets the writing budget of one poll (s >= 0; RTCTL_REC_EMIT_BUDGET_S by
 * default; 0, in tests, writes one batch per poll). */
void rtctl_rec_set_emit_budget(struct rtctl_rec *r, double s);

/* Writes everything left and the counts, closes: waits for the disk as
 * long as it takes unless give_up (NULL: never; rtctl: a signal since
 * the recording ended) says to leave the file short. 0, or -1 (printed). */
int rtctl_rec_close(struct rtctl_rec *r, bool (*give_up)(void));

#endif
