/*
 * loadcelld_link.c - the CAN port with back-off (see loadcelld_link.h).
 */
#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>

#include "drivers/loadcell/loadcelld_link.h"

void lcd_link_init(struct lcd_link *l, const char *ifname, const struct can_filter *filter)
{
	memset(l, 0, sizeof *l);
	snprintf(l->ifname, sizeof l->ifname, "%s", ifname);
	l->filter = *filter;
	l->port.fd = -1;
	l->backoff_ms = LCD_LINK_BACKOFF_MIN_MS;
}

static void backoff(struct lcd_link *l, int64_t now_ns)
{
	l->retry_at_ns = now_ns + (int64_t)l->backoff_ms * 1000000;
	l->backoff_ms *= 2;
	if (l->backoff_ms > LCD_LINK_BACKOFF_MAX_MS)
		l->backoff_ms = LCD_LINK_BACKOFF_MAX_MS;
}

enum lcd_link_event lcd_link_service(struct lcd_link *l, int64_t now_ns)
{
	if (l->open || now_ns < l->retry_at_ns)
		return LCD_LINK_NONE;
	if (can_port_open(&l->port, l->ifname, &l->filter, 1, l->err) < 0) {
		backoff(l, now_ns);
		return LCD_LINK_OPEN_FAILED;
	}
	l->open = true;
	l->opens++;
	l->backoff_ms = LCD_LINK_BACKOFF_MIN_MS;
	return LCD_LINK_OPENED;
}

int lcd_link_arm(struct lcd_link *l, struct io_uring *ring)
{
	if (!l->open || l->inflight)
		return 0;
	struct io_uring_sqe *sqe = io_uring_get_sqe(ring);
	if (!sqe)
		return -EBUSY;
	if (l->poll_next) { /* the last receive found nothing: wait until readable */
		io_uring_prep_poll_add(sqe, l->port.fd, POLLIN);
		l->inflight = LCD_LINK_UD_POLL;
	} else {
		can_port_prep_recv(&l->port, sqe, &l->slot);
		l->inflight = LCD_LINK_UD_RECV;
	}
	io_uring_sqe_set_data64(sqe, l->inflight);
	return 0;
}

static int lost(struct lcd_link *l, const char *why, int64_t now_ns, enum lcd_link_event *ev)
{
	snprintf(l->err, sizeof l->err, "CAN %s: %s", l->ifname, why);
	lcd_link_close(l);
	l->losses++;
	backoff(l, now_ns);
	*ev = LCD_LINK_LOST;
	return -1;
}

int lcd_link_complete(struct lcd_link *l, unsigned ud, int res, struct can_frame *f,
		      int64_t *t_ns, int64_t now_ns, enum lcd_link_event *ev)
{
	*ev = LCD_LINK_NONE;
	l->inflight = 0;
	if (!l->open)
		return 0;
	if (ud == LCD_LINK_UD_POLL) {
		if (res < 0)
			return lost(l, strerror(-res), now_ns, ev);
		if (res & (POLLHUP | POLLERR | POLLNVAL))
			return lost(l, res & POLLHUP ? "the peer hung up" : "error on the socket",
				    now_ns, ev);
		l->poll_next = false; /* readable: the next lcd_link_arm receives */
		return 0;
	}
	if (res == -EAGAIN || res == -EINTR) {
		l->poll_next = res == -EAGAIN;
		return 0;
	}
	int rc = can_port_complete_recv(&l->port, &l->slot, res, f, t_ns);
	if (rc >= 0)
		return rc;
	if (rc == -ECONNRESET)
		return lost(l, "the hub went away (connection closed)", now_ns, ev);
	return lost(l, strerror(-rc), now_ns, ev);
}

int64_t lcd_link_retry_at(const struct lcd_link *l)
{
	return l->open ? INT64_MAX : l->retry_at_ns;
}

uint64_t lcd_link_filtered(const struct lcd_link *l)
{
	return l->filtered + (l->open ? l->port.filtered : 0);
}

void lcd_link_close(struct lcd_link *l)
{
	if (!l->open)
		return;
	l->filtered += l->port.filtered;
	can_port_close(&l->port);
	l->open = false;
	l->inflight = 0;
	l->poll_next = false;
}
