/*
 * can_port.h - the CAN transport under servod, loadcelld and rigsim, chosen
 * by the interface name in the config:
 *   "can0", "vcan0", ...  a SocketCAN raw socket on that interface: receive
 *                          filters, error frames enabled, kernel receive
 *                          timestamps;
 *   "hub:PATH"            the emulator's CAN hub on the Unix socket PATH (for
 *                          kernels without CAN): the same struct can_frame
 *                          records, broadcast to every other client, with the
 *                          hub's receive time; filters applied here.
 * Above this interface the drivers cannot tell the two apart: both deliver
 * (frame, CLOCK_MONOTONIC time), error frames included, through the same
 * non-blocking calls or the same io_uring submission.
 *
 * Invariants: sockets are non-blocking and close-on-exec; send never
 * blocks (a full queue is -EAGAIN, counted); a received frame that fails
 * the filters is counted and not delivered; error frames always pass.
 */
#ifndef RTRIG_DRIVERS_CAN_PORT_H
#define RTRIG_DRIVERS_CAN_PORT_H

#include <linux/can.h>
#include <liburing.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/socket.h>
#include <sys/uio.h>

#define CAN_PORT_ERR_MAX 256
#define CAN_PORT_MAX_FILTERS 16
#define CAN_HUB_PREFIX "hub:"

/* What travels over the hub's socket: one frame and the hub's time. */
struct can_hub_msg {
	struct can_frame frame;
	int64_t t_ns; /* CLOCK_MONOTONIC, stamped by the hub on receipt */
};

enum can_port_kind { CAN_PORT_SOCKETCAN, CAN_PORT_HUB };

struct can_port {
	int fd;
	enum can_port_kind kind;
	char name[108];
	struct can_filter filters[CAN_PORT_MAX_FILTERS];
	size_t nfilters;
	uint64_t rx, tx, tx_full, filtered;
};

/* One receive in flight (io_uring) or at hand: the buffers recvmsg needs. */
struct can_rx_slot {
	struct msghdr msg;
	struct iovec iov;
	union {
		struct can_frame frame;
		struct can_hub_msg hub;
	} buf;
	char cmsg[64];
};

/* nflt filters (0: everything). 0, or -1 with err naming the interface. */
int can_port_open(struct can_port *p, const char *ifname, const struct can_filter *flt,
		  size_t nflt, char err[CAN_PORT_ERR_MAX]);
void can_port_close(struct can_port *p);

/* Sends one frame. 0, -EAGAIN (queue full; counted), or another -errno. */
int can_port_send(struct can_port *p, const struct can_frame *f);

/* Receives one frame if there is one: 1, 0 (none waiting), or -errno
 * (-ECONNRESET when the hub went away). */
int can_port_recv(struct can_port *p, struct can_frame *f, int64_t *t_ns);

/* io_uring: prepares a receive into slot s; its completion (res) gives
 * 1 with the frame, 0 when it was filtered out, or -errno. */
void can_port_prep_recv(struct can_port *p, struct io_uring_sqe *sqe, struct can_rx_slot *s);
int can_port_complete_recv(struct can_port *p, struct can_rx_slot *s, int res,
			   struct can_frame *f, int64_t *t_ns);

/* True when the frame passes the port's filters (error frames always). */
int can_port_accepts(const struct can_port *p, const struct can_frame *f);

#endif
