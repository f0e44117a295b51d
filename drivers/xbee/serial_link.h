/*
 * serial_link.h - xbeed's serial port: opened raw (termios, configured
 * baud, O_NONBLOCK), read through io_uring with the read resubmitted after
 * every completion (and a poll armed when the port has nothing yet), and
 * reopened with back-off when the device disappears (a USB serial adapter
 * unplugged), without the caller exiting.
 *
 * Invariants
 *  - At most one read or poll is in flight; its buffer is the link's own.
 *  - Every state change (opened, lost, reopen failed) is reported once
 *    through on_event with a message naming the device and the reason.
 *  - Back-off doubles from 100 ms to 5 s while reopening fails, and starts
 *    over after a successful open.
 */
#ifndef RTRIG_DRIVERS_XBEE_SERIAL_LINK_H
#define RTRIG_DRIVERS_XBEE_SERIAL_LINK_H

#include <liburing.h>
#include <stddef.h>
#include <stdint.h>

#define SERIAL_ERR_MAX 256
#define SERIAL_BUF 4096
#define SERIAL_BACKOFF_MIN_MS 100
#define SERIAL_BACKOFF_MAX_MS 5000

enum serial_event {
	SERIAL_OPENED,      /* the port is open and configured */
	SERIAL_LOST,        /* it went away (EOF, EIO, hang-up): reopening */
	SERIAL_OPEN_FAILED, /* a reopen attempt failed; trying again later */
};

struct serial_link;
typedef void (*serial_bytes_fn)(void *arg, const uint8_t *b, size_t n);
typedef void (*serial_event_fn)(void *arg, enum serial_event ev, const char *msg);

struct serial_link {
	char path[256];
	int baud;
	int fd;               /* -1 while closed */
	struct io_uring ring;
	int ring_ok;
	int inflight;         /* 0, OP_READ or OP_POLL */
	int64_t retry_at_ns;  /* next reopen attempt while closed */
	int backoff_ms;
	uint64_t bytes, opens, losses, open_failures;
	serial_bytes_fn on_bytes;
	serial_event_fn on_event;
	void *arg;
	uint8_t buf[SERIAL_BUF];
};

/* The termios speed of a baud rate, or 0 when it has none. */
unsigned serial_speed(int baud);

/*
 * Sets the link up and tries the first open (a missing device is not an
 * error: it is retried). 0, or -1 with err for what cannot work at all
 * (no io_uring, an unsupported baud rate).
 */
int serial_link_init(struct serial_link *l, const char *path, int baud, serial_bytes_fn on_bytes,
		     serial_event_fn on_event, void *arg, char err[SERIAL_ERR_MAX]);

/* Runs the link for up to timeout_ms: delivers bytes, handles loss and
 * reopening. Returns 0, or a negative errno on an io_uring failure. */
int serial_link_run(struct serial_link *l, int timeout_ms);

void serial_link_close(struct serial_link *l);

#endif
