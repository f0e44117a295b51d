/*
 * xbeed_proc_fx.h - the fixture of the tests that run the xbeed daemon as a
 * child process (test_xbeed_proc, test_xbeed_proc_service): a temporary
 * directory with the pty's symlink (standing in for the XBee's USB serial
 * adapter, as xbeed.device names /dev/ttyUSB0), xbeed's log, a file for
 * bad configurations and an sd_notify socket path; a bus instance of the
 * test's own; xbeed started and stopped on it and its `xbee` channel read.
 *
 * Invariant: xbp_teardown() removes everything xbp_setup() and the case
 * made (the child, the pty, the files, the directory, the segment), so a
 * failed case leaves nothing behind for the next.
 */
#ifndef RTRIG_TESTS_XBEED_XBEED_PROC_FX_H
#define RTRIG_TESTS_XBEED_XBEED_PROC_FX_H

#include <stdbool.h>
#include <stdint.h>
#include <sys/types.h>

#include "shm/bus.h"
#include "shm/channels.h"
#include "tests/xbeed/xbeed_testlib.h"

#ifndef XBEED_BIN
#error "XBEED_BIN must name the xbeed binary"
#endif

#define NO_DATA_S "0.3" /* xbeed.no_data_s as start_xbeed() sets it */
#define NO_DATA_MS 300
#define WAIT_MS 10000 /* generous bound for anything to arrive */

struct fx {
	char dir[64], link[96], log[96], ini[96], sock[96];
	int notify_fd;        /* the test's NOTIFY_SOCKET, or -1 */
	const char *inst;
	int master, slave;
	pid_t pid;
	struct bus_reader *r;
	uint64_t seen_no_data; /* NO_DATA records skipped while reading samples */
};

extern struct fx fx;

/* cmocka setup and teardown of every case: fx fresh, then all of it gone. */
int xbp_setup(void **state);
int xbp_teardown(void **state);

/* A new pty, its slave raw and held open (so what the test writes before
 * xbeed opens it waits, unmangled, in the line discipline), then the symlink
 * xbeed.device names. */
void pty_plug(void);

/* The adapter unplugged: the pty gone and its name with it. */
void pty_unplug(void);

/* xbeed's log so far; whether it says what within timeout_ms. */
const char *log_text(void);
bool log_has(const char *what, int timeout_ms);

/* Starts xbeed on config/sim.ini with the test's device, instance and
 * no-data time (API mode 2), its stderr in the log, NOTIFY_SOCKET set when
 * fx.notify_fd is open; attaches the reader and waits for its I/O loop. */
void start_xbeed(void);

/* SIGTERM: asserts exit 0 and "stopping" in the log. */
void stop_xbeed(void);

/* The next record within timeout_ms; 1, or 0 on timeout. Records are never
 * lost to lapping here (the ring holds far more than a test sends). */
int next_rec(struct ch_xbee_rec *rec, int timeout_ms);

/* The next sample record (skipping and counting NO_DATA records, which a
 * slow turn of this machine may put between two writes: they must carry
 * the last sample's values). */
void next_sample(struct ch_xbee_rec *rec, const struct ch_xbee_rec *prev);

/* Writes the stream to the pty's master. */
void send_stream(const struct xbt_stream *s);

#endif
