/*
 * servod_sdo.h - servod's expedited SDO client for one drive, pure (frames
 * in and out, the caller's clock): one request in flight, answered by the
 * matching response, aborted by the server (the code and its CiA 301 text
 * given back), or timed out after sdo_timeout and retried sdo_retries
 * times, then abandoned with an abort 0x05040000 sent to the server.
 *
 * Invariants: a response is taken only when its kind, index and sub-index
 * match the request in flight (anything else from the server is counted in
 * `stray` and changes nothing); at most one request is in flight; every
 * request ends in exactly one of done / aborted / timed out.
 */
#ifndef RTRIG_DRIVERS_SERVO_SERVOD_SDO_H
#define RTRIG_DRIVERS_SERVO_SERVOD_SDO_H

#include <linux/can.h>
#include <stdbool.h>
#include <stdint.h>

#include "drivers/servo/canopen.h"

enum servod_sdo_result {
	SERVOD_SDO_PENDING,   /* still waiting (or the frame was not the answer) */
	SERVOD_SDO_DONE,      /* answered: *value is the uploaded value (0 after a download) */
	SERVOD_SDO_ABORTED,   /* the server aborted: *value is the abort code */
	SERVOD_SDO_RETRY,     /* timed out, sent again: the frame to send is in *f */
	SERVOD_SDO_TIMED_OUT, /* no answer after the retries: an abort to send is in *f */
};

struct servod_sdo {
	unsigned node;
	int64_t timeout_ns;
	int retries;
	bool busy;
	struct co_sdo req;
	int64_t sent_ns;
	int sends;                  /* of the request in flight */
	uint64_t requests, retried, timeouts, aborts, stray;
};

void servod_sdo_init(struct servod_sdo *c, unsigned node, int64_t timeout_ns, int retries);
/* Starts a request (CO_SDO_DOWNLOAD_REQ with size 1..4, or CO_SDO_UPLOAD_REQ);
 * the frame to send is in *f. -1 when one is in flight or the request is bad. */
int servod_sdo_start(struct servod_sdo *c, const struct co_sdo *req, struct can_frame *f,
		     int64_t now_ns);
/* A frame from the bus: DONE or ABORTED when it answers the request. */
enum servod_sdo_result servod_sdo_rx(struct servod_sdo *c, const struct can_frame *f,
				     uint32_t *value);
/* Time passes: PENDING, RETRY or TIMED_OUT (with a frame in *f). */
enum servod_sdo_result servod_sdo_poll(struct servod_sdo *c, int64_t now_ns, struct can_frame *f);
/* Forgets the request in flight (the drive rebooted). */
void servod_sdo_cancel(struct servod_sdo *c);

#endif
