/*
 * rtloop_chan.h - rtloop's view of the four device channels (xbee, servo,
 * loadcell, stepper): attaching to them at start, and per cycle the latest
 * record of each with its freshness, turned into struct ctl_inputs.
 *
 * Freshness of a channel in a cycle (enum ctl_fresh):
 *   DEAD   the non-real-time thread found no writer holding the channel's
 *          lock (bus_reader_writer_alive, one system call, every
 *          rtloop.dead_check_s) and handed that to the cycle in `dead`;
 *   STALE  the writer's heartbeat is older than the channel's window
 *          (a memory read), or it has published no record yet, or the
 *          driver itself flags its data stale (loadcell CH_LOADCELL_STALE
 *          or its CAN bus off, CH_LOADCELL_BUS_OFF;
 *          xbee link_state != 0; servo heartbeat lost or bus off);
 *   FRESH  otherwise.
 * The heartbeat is the driver's promise that its latest record is current
 * (DESIGN §3: a writer with nothing new refreshes it), so the record's own
 * age is not judged.
 *
 * Invariants
 *  - rtl_chan_sample() is real-time safe: bus_reader_latest and heartbeat
 *    reads only; no system call, no allocation.
 *  - The reader handles in struct rtl_chans belong to the control thread
 *    once it runs; the non-real-time thread uses its own handles
 *    (handles are not thread-safe).
 *  - `dead` is one word: bit ch set = channel ch dead. It carries no other
 *    data, so it is stored and loaded relaxed.
 */
#ifndef RTRIG_RTLOOP_RTLOOP_CHAN_H
#define RTRIG_RTLOOP_RTLOOP_CHAN_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "rtloop/cfg.h"
#include "rtloop/ctl_controller.h"
#include "shm/bus.h"
#include "shm/channels.h"

struct rtl_chans {
	struct bus_reader *r[CTL_CHAN_COUNT];
	int64_t window_ns[CTL_CHAN_COUNT];
	_Atomic uint32_t dead;  /* written by the non-RT thread */
	/* the latest records, as read in the last cycle */
	struct ch_xbee_rec xbee;
	struct ch_servo_rec servo;
	struct ch_loadcell_rec loadcell;
	struct ch_stepper_rec stepper;
	bool have[CTL_CHAN_COUNT];
};

/* Channel name and record layout of each enum ctl_chan. */
const char *rtl_chan_channel(enum ctl_chan ch);
uint32_t rtl_chan_type(enum ctl_chan ch);
uint32_t rtl_chan_size(enum ctl_chan ch);

/*
 * Opens a reader on each device channel of `instance`, waiting up to
 * timeout_s for writers that have not created theirs yet (polling every
 * 10 ms; stop_fd, if >= 0 and readable (a signalfd), abandons the wait). Prints one
 * line to stderr when it has to wait. 0; 1 when a signal stopped the wait (a
 * stop asked for, not a failure: err names what was still missing); or -1
 * with err naming each missing channel, why, and the fix. Unless 0,
 * nothing stays open.
 */
int rtl_chan_attach(struct bus_reader *out[CTL_CHAN_COUNT], const char *instance,
		    double timeout_s, int stop_fd, char err[CFG_ERR_MAX]);

void rtl_chan_close(struct bus_reader *r[CTL_CHAN_COUNT]);

/* Pure: the freshness rule above. */
enum ctl_fresh rtl_fresh(bool dead, bool have_record, bool driver_stale, int64_t heartbeat_ns,
			 int64_t now_ns, int64_t window_ns);

/* Control thread: reads every channel's latest record at now_ns and fills
 * in (values, sample counter, limit switches, chan[]); requests untouched. */
void rtl_chan_sample(struct rtl_chans *c, int64_t now_ns, struct ctl_inputs *in);

#endif
