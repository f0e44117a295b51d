/*
 * sock_server.h - the control socket's transport: a Unix stream socket,
 * connections authorised at accept (sock_auth.h), requests framed one per
 * line, one reply line per request, in order. What a request means is the
 * caller's (a line callback); this file only moves bytes.
 *
 * Invariants
 *  - Runs in the non-real-time thread, never blocks: every descriptor is
 *    non-blocking and driven by the caller's poll().
 *  - A client has at most one request in progress: further lines wait in
 *    its buffer until the reply to the current one is queued, so replies
 *    come back in request order.
 *  - A line longer than SOCK_LINE_MAX is answered with an error and
 *    skipped to its end; a client whose replies pile up beyond
 *    SOCK_OUT_MAX (it does not read) is dropped.
 *  - The socket file is created with the configured mode and group, and
 *    removed by sock_server_close(); a stale file from a dead rtloop is
 *    replaced, a live one is refused.
 */
#ifndef RTRIG_RTLOOP_SOCK_SERVER_H
#define RTRIG_RTLOOP_SOCK_SERVER_H

#include <poll.h>
#include <stdbool.h>
#include <stddef.h>
#include <sys/types.h>

#include "rtloop/sock_auth.h"
#include "rtloop/sock_parse.h"

#define SOCK_MAX_CLIENTS 16
#define SOCK_OUT_MAX (64 * 1024)
#define SOCK_ERR_MAX 512

struct sock_client {
	int fd;                       /* -1: slot unused */
	struct sock_peer peer;
	char in[SOCK_LINE_MAX + 2];
	size_t nin;
	bool discarding;              /* skipping the rest of an over-long line */
	bool busy;                    /* a request awaits its reply */
	bool eof;                     /* peer shut its side: close once idle */
	char out[SOCK_OUT_MAX];
	size_t nout;
	void *user;                   /* the caller's, for a busy request */
};

/*
 * A complete line of client c (without its LF). Return 0 after queuing the
 * reply with sock_client_reply(), or 1 to keep the client busy until the
 * caller replies later.
 */
typedef int (*sock_line_fn)(void *arg, struct sock_client *c, const char *line, size_t len);

struct sock_server {
	int lfd;
	char path[108];
	gid_t group;                  /* authorised group, (gid_t)-1 = root only */
	char group_name[48];
	struct sock_client c[SOCK_MAX_CLIENTS];
	sock_line_fn on_line;
	void *arg;
};

/* The closed state (no socket, no client): what sock_server_close() may be
 * called on before, or without, sock_server_open(). */
void sock_server_init(struct sock_server *s);

/* Creates, binds and listens. file_group: group of the socket file
 * ((gid_t)-1: leave). 0, or -1 with err naming the path, reason and fix. */
int sock_server_open(struct sock_server *s, const char *path, int mode, gid_t group,
		     const char *group_name, sock_line_fn on_line, void *arg,
		     char err[SOCK_ERR_MAX]);

/* Closes every client and the listener and removes the socket file. */
void sock_server_close(struct sock_server *s);

/* Fills pfd[] (at most 1 + SOCK_MAX_CLIENTS) for poll(); returns the count. */
size_t sock_server_pollfds(const struct sock_server *s, struct pollfd *pfd);

/* Handles what poll() found on the descriptors sock_server_pollfds() gave. */
void sock_server_service(struct sock_server *s, const struct pollfd *pfd, size_t n);

/* Queues one reply line (a LF is added) and ends the client's busy state
 * (the lines it sent meanwhile are handled at the next service call). A
 * client that disconnected while busy keeps its slot until this call. */
void sock_client_reply(struct sock_server *s, struct sock_client *c, const char *text);

#endif
