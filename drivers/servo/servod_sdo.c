/*
 * servod_sdo.c - servod's expedited SDO client (see servod_sdo.h).
 */
#include <string.h>

#include "drivers/servo/servod_sdo.h"

void servod_sdo_init(struct servod_sdo *c, unsigned node, int64_t timeout_ns, int retries)
{
	memset(c, 0, sizeof *c);
	c->node = node;
	c->timeout_ns = timeout_ns;
	c->retries = retries;
}

int servod_sdo_start(struct servod_sdo *c, const struct co_sdo *req, struct can_frame *f,
		     int64_t now_ns)
{
	if (c->busy || (req->kind != CO_SDO_DOWNLOAD_REQ && req->kind != CO_SDO_UPLOAD_REQ) ||
	    (req->kind == CO_SDO_DOWNLOAD_REQ && (req->size < 1 || req->size > 4)))
		return -1;
	if (co_sdo_encode_request(f, c->node, req) < 0)
		return -1;
	c->req = *req;
	c->busy = true;
	c->sent_ns = now_ns;
	c->sends = 1;
	c->requests++;
	return 0;
}

enum servod_sdo_result servod_sdo_rx(struct servod_sdo *c, const struct can_frame *f,
				     uint32_t *value)
{
	struct co_sdo r;
	enum co_sdo_verdict v = co_sdo_decode_response(f, c->node, &r);
	if (v == CO_SDO_NOT_SDO)
		return SERVOD_SDO_PENDING;
	if (!c->busy || v != CO_SDO_OK || r.index != c->req.index || r.sub != c->req.sub) {
		c->stray++;
		return SERVOD_SDO_PENDING;
	}
	if (r.kind == CO_SDO_ABORT) {
		c->busy = false;
		c->aborts++;
		*value = r.value;
		return SERVOD_SDO_ABORTED;
	}
	bool match = (c->req.kind == CO_SDO_DOWNLOAD_REQ && r.kind == CO_SDO_DOWNLOAD_RESP) ||
		     (c->req.kind == CO_SDO_UPLOAD_REQ && r.kind == CO_SDO_UPLOAD_RESP);
	if (!match) {
		c->stray++;
		return SERVOD_SDO_PENDING;
	}
	c->busy = false;
	*value = r.kind == CO_SDO_UPLOAD_RESP ? r.value : 0;
	return SERVOD_SDO_DONE;
}

enum servod_sdo_result servod_sdo_poll(struct servod_sdo *c, int64_t now_ns, struct can_frame *f)
{
	if (!c->busy || now_ns - c->sent_ns < c->timeout_ns)
		return SERVOD_SDO_PENDING;
	if (c->sends <= c->retries) {
		(void)co_sdo_encode_request(f, c->node, &c->req); /* accepted at start */
		c->sends++;
		c->sent_ns = now_ns;
		c->retried++;
		return SERVOD_SDO_RETRY;
	}
	struct co_sdo a = { .kind = CO_SDO_ABORT, .index = c->req.index, .sub = c->req.sub,
			    .value = CO_ABORT_TIMEOUT };
	(void)co_sdo_encode_request(f, c->node, &a);
	c->busy = false;
	c->timeouts++;
	return SERVOD_SDO_TIMED_OUT;
}

void servod_sdo_cancel(struct servod_sdo *c)
{
	c->busy = false;
}
