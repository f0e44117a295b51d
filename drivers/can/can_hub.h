/*
 * can_hub.h - the emulator's CAN bus for kernels without CAN: a Unix
 * SOCK_SEQPACKET socket on which every client's frame (a struct
 * can_hub_msg) is stamped with the hub's CLOCK_MONOTONIC time and sent to
 * every other client, as a CAN bus delivers to every other node. rigsim
 * runs it; `build/bin/canhub PATH` runs one alone.
 *
 * It also plays the interface's state as SocketCAN reports it to a raw
 * socket (net/can/raw.c): can_hub_set_down() takes the interface down
 * (every client gets ENETDOWN once, as does a client that connects while
 * it is down, as raw_bind() on a down interface; no frame travels until it
 * is up again, with no report of that: the frames resume; a frame sent
 * meanwhile is dropped and counted in dropped_down, where SocketCAN's send
 * would fail with ENETDOWN), and
 * can_hub_unregister() removes it (every client gets ENODEV and is
 * dropped, as the kernel unbinds its sockets; a reconnection is the
 * interface registered again).
 *
 * Invariants: the hub never blocks on a client: a client whose socket is
 * full misses that frame (counted per client, like a controller's receive
 * overflow); a client that goes away is dropped; at most CAN_HUB_MAX_CLIENTS.
 * An interface error is never lost that way, as the kernel's pending
 * socket error is not: one that finds the client's socket full is owed
 * (pending_err) and sent as soon as the socket has room, before any later
 * frame (frames meanwhile are missed and counted); an unregistered client
 * is dropped once its ENODEV is sent, or after CAN_HUB_NOTE_WAIT_MS if it
 * never reads (counted in notes_lost: it then sees the hub go away), and
 * what it sent is drained before the close (a Unix socket closed with
 * unread data resets its peer ahead of what is queued for it). The
 * hub delivers an error after the frames already queued, where SocketCAN
 * reports it before them; the drivers handle either order.
 * Only the hub's thread touches the client table; the state requests from
 * other threads are single words it applies at its next turn.
 */
#ifndef RTRIG_DRIVERS_CAN_HUB_H
#define RTRIG_DRIVERS_CAN_HUB_H

#include <stdbool.h>
#include <stdint.h>

#include "drivers/can/can_port.h"

#define CAN_HUB_MAX_CLIENTS 32
#define CAN_HUB_NOTE_WAIT_MS 2000

struct can_hub {
	int listen_fd;
	int lock_fd;                  /* PATH.lock, flocked while the hub lives */
	int fds[CAN_HUB_MAX_CLIENTS];
	uint64_t dropped[CAN_HUB_MAX_CLIENTS];
	int pending_err[CAN_HUB_MAX_CLIENTS];  /* errno owed to the client, 0: none */
	int64_t gone_ns[CAN_HUB_MAX_CLIENTS];  /* unregistered: dropped by then, 0: not */
	int nclients;
	uint64_t frames, dropped_total, refused_clients;
	uint64_t notes_lost;    /* ENODEV never delivered: the client did not read */
	uint64_t dropped_down;  /* frames sent while the interface was down */
	int down_req;           /* can_hub_set_down(), any thread */
	int unregister_req;     /* can_hub_unregister(), any thread */
	bool down;              /* the state the hub's thread applies */
	char path[108];
};

/* Listens on path, replacing the socket file of a hub that died; refuses a
 * path another live hub serves (PATH.lock, flocked for the hub's lifetime,
 * holds its pid; removed by can_hub_close). 0, or -1 with err. */
int can_hub_open(struct can_hub *h, const char *path, char err[CAN_PORT_ERR_MAX]);
/* Serves for up to timeout_ms (accepts, relays). 0, or -errno. */
int can_hub_run(struct can_hub *h, int timeout_ms);
/* Sends a frame from the hub itself to every client (fault injection);
 * call it from the thread that runs the hub. */
void can_hub_inject(struct can_hub *h, const struct can_frame *f);
/* The interface down (true) or up again; from any thread, applied at the
 * hub's next turn (within can_hub_run's timeout). */
void can_hub_set_down(struct can_hub *h, bool down);
/* The interface unregistered: every client connected then gets ENODEV and
 * is dropped; from any thread, applied at the hub's next turn. */
void can_hub_unregister(struct can_hub *h);
/* Clients connected now; safe from another thread than the hub's (the
 * count is stored atomically, a value, not a synchronisation point). */
int can_hub_clients(const struct can_hub *h);
void can_hub_close(struct can_hub *h);

#endif
