/*
 * can_hub.c - the emulator's CAN hub (see can_hub.h).
 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "drivers/can/can_hub.h"

static int64_t mono_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* Removes PATH.lock and drops the lock (in that order: whoever opens the
 * name next gets a new file, never this one unlocked). */
static void unlock(const char *path, int fd)
{
	char lockp[sizeof ((struct sockaddr_un *)0)->sun_path + 8];
	snprintf(lockp, sizeof lockp, "%s.lock", path);
	if (unlink(lockp) < 0 && errno != ENOENT)
		fprintf(stderr, "CAN hub %s: cannot remove %s: %s\n", path, lockp, strerror(errno));
	close(fd);
}

/* PATH.lock, locked (flock, exclusive) for the hub's lifetime with the
 * hub's pid in it: a second hub on the path is refused by the lock, never
 * by probing the live hub's socket (which would disturb it), and two hubs
 * starting on a dead hub's socket cannot both take it. The fd, or -1. */
static int take_lock(const char *path, char err[CAN_PORT_ERR_MAX])
{
	char lockp[sizeof ((struct sockaddr_un *)0)->sun_path + 8];
	snprintf(lockp, sizeof lockp, "%s.lock", path);
	int fd = open(lockp, O_RDWR | O_CREAT | O_CLOEXEC, 0640);
	if (fd < 0) {
		snprintf(err, CAN_PORT_ERR_MAX,
			 "CAN hub %s: cannot open its lock file %s: %s (the directory must be "
			 "writable by the hub)",
			 path, lockp, strerror(errno));
		return -1;
	}
	if (flock(fd, LOCK_EX | LOCK_NB) < 0) {
		int e = errno;
		char pid[24] = "";
		ssize_t n = pread(fd, pid, sizeof pid - 1, 0);
		pid[n > 0 ? n : 0] = '\0';
		pid[strcspn(pid, "\n")] = '\0';
		if (e == EWOULDBLOCK)
			snprintf(err, CAN_PORT_ERR_MAX,
				 "CAN hub %s: another hub%s%s%s serves this path (%s is locked): "
				 "stop it, or give this one another path",
				 path, pid[0] ? " (pid " : "", pid, pid[0] ? ")" : "", lockp);
		else
			snprintf(err, CAN_PORT_ERR_MAX, "CAN hub %s: cannot lock %s: %s", path,
				 lockp, strerror(e));
		close(fd);
		return -1;
	}
	char pid[24];
	int len = snprintf(pid, sizeof pid, "%d\n", (int)getpid());
	if (ftruncate(fd, 0) < 0 || pwrite(fd, pid, (size_t)len, 0) != len) {
		snprintf(err, CAN_PORT_ERR_MAX, "CAN hub %s: cannot write its pid into %s: %s",
			 path, lockp, strerror(errno));
		close(fd);
		return -1;
	}
	return fd;
}

int can_hub_open(struct can_hub *h, const char *path, char err[CAN_PORT_ERR_MAX])
{
	memset(h, 0, sizeof *h);
	h->listen_fd = h->lock_fd = -1;
	struct sockaddr_un a = { .sun_family = AF_UNIX };
	if (strlen(path) >= sizeof a.sun_path) {
		snprintf(err, CAN_PORT_ERR_MAX, "CAN hub %.60s...: path too long", path);
		return -1;
	}
	memcpy(a.sun_path, path, strlen(path) + 1);
	snprintf(h->path, sizeof h->path, "%s", path);
	int lk = take_lock(path, err);
	if (lk < 0)
		return -1;
	/* the path is ours: a socket there is a dead hub's */
	struct stat st;
	if (lstat(path, &st) == 0) {
		if (!S_ISSOCK(st.st_mode)) {
			snprintf(err, CAN_PORT_ERR_MAX,
				 "CAN hub %s: the path exists and is not a socket: remove it, or "
				 "give the hub another path",
				 path);
			goto fail_lock;
		}
		if (unlink(path) < 0 && errno != ENOENT) {
			snprintf(err, CAN_PORT_ERR_MAX,
				 "CAN hub %s: cannot remove a dead hub's socket: %s", path,
				 strerror(errno));
			goto fail_lock;
		}
	}
	int fd = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
	if (fd < 0) {
		snprintf(err, CAN_PORT_ERR_MAX, "CAN hub %s: socket: %s", path, strerror(errno));
		goto fail_lock;
	}
	if (bind(fd, (struct sockaddr *)&a, sizeof a) < 0 || listen(fd, 16) < 0) {
		snprintf(err, CAN_PORT_ERR_MAX, "CAN hub %s: cannot listen: %s", path, strerror(errno));
		close(fd);
		goto fail_lock;
	}
	h->listen_fd = fd;
	h->lock_fd = lk;
	return 0;
fail_lock:
	unlock(path, lk);
	return -1;
}

static void drop_client(struct can_hub *h, int i)
{
	const int last = h->nclients - 1;
	close(h->fds[i]);
	h->fds[i] = h->fds[last];
	h->dropped[i] = h->dropped[last];
	h->pending_err[i] = h->pending_err[last];
	h->gone_ns[i] = h->gone_ns[last];
	__atomic_store_n(&h->nclients, last, __ATOMIC_RELAXED);
}

/* Drops client i after its ENODEV: shut down both ways first (its sends
 * fail from then on, EPIPE), then what it sent is read and discarded, so
 * the close finds nothing unread: closing a Unix socket with unread data
 * sets ECONNRESET on the peer, which its next recv reports before the
 * frames and the ENODEV still queued for it (net/unix/af_unix.c,
 * unix_release_sock). */
static void retire_client(struct can_hub *h, int i)
{
	struct can_hub_msg m;
	if (shutdown(h->fds[i], SHUT_RDWR) == 0)
		while (recv(h->fds[i], &m, sizeof m, MSG_DONTWAIT) > 0) {
		}
	drop_client(h, i);
}

/* Sends client i the error it is owed, if its socket has room: true when
 * nothing is owed any more. */
static bool flush_note(struct can_hub *h, int i)
{
	if (!h->pending_err[i])
		return true;
	struct can_hub_msg m = { .t_ns = -h->pending_err[i] };
	ssize_t n = send(h->fds[i], &m, sizeof m, MSG_DONTWAIT | MSG_NOSIGNAL);
	if (n == (ssize_t)sizeof m) {
		h->pending_err[i] = 0;
		return true;
	}
	if (n < 0 && (errno == EPIPE || errno == ECONNRESET || errno == ENOTCONN))
		h->pending_err[i] = 0; /* the client went away: its recv says so */
	return !h->pending_err[i]; /* EAGAIN, ENOBUFS, ...: owed still */
}

/* The interface's socket error to client i (see can_hub_msg), now or as
 * soon as its socket has room. */
static void note(struct can_hub *h, int i, int err)
{
	h->pending_err[i] = err;
	flush_note(h, i);
}

/* Owed errors sent where there is room; unregistered clients dropped once
 * told (or at their deadline, the note lost). From the last client, so
 * drop_client keeps the indices still to visit. */
static void serve_notes(struct can_hub *h, int64_t now)
{
	for (int i = h->nclients - 1; i >= 0; i--) {
		bool told = flush_note(h, i);
		if (!h->gone_ns[i])
			continue;
		if (!told && now < h->gone_ns[i])
			continue;
		if (!told)
			h->notes_lost++;
		retire_client(h, i);
	}
}

/* The requests of can_hub_set_down() and can_hub_unregister(). */
static void apply_requests(struct can_hub *h)
{
	const int64_t now = mono_ns();
	if (__atomic_exchange_n(&h->unregister_req, 0, __ATOMIC_ACQUIRE)) {
		for (int i = 0; i < h->nclients; i++)
			if (!h->gone_ns[i]) {
				h->gone_ns[i] = now + (int64_t)CAN_HUB_NOTE_WAIT_MS * 1000000;
				h->pending_err[i] = ENODEV; /* supersedes an owed ENETDOWN */
			}
	}
	bool down = __atomic_load_n(&h->down_req, __ATOMIC_ACQUIRE) != 0;
	if (down && !h->down)
		for (int i = 0; i < h->nclients; i++)
			if (!h->gone_ns[i])
				note(h, i, ENETDOWN);
	h->down = down;
	serve_notes(h, now);
}

void can_hub_set_down(struct can_hub *h, bool down)
{
	__atomic_store_n(&h->down_req, down ? 1 : 0, __ATOMIC_RELEASE);
}

void can_hub_unregister(struct can_hub *h)
{
	__atomic_store_n(&h->unregister_req, 1, __ATOMIC_RELEASE);
}

static void relay(struct can_hub *h, int from, struct can_hub_msg *m)
{
	if (h->down) { /* a down interface neither sends nor receives */
		h->dropped_down++;
		return;
	}
	m->t_ns = mono_ns();
	h->frames++;
	for (int j = 0; j < h->nclients; j++) {
		if (j == from || h->gone_ns[j])
			continue; /* the sender, or a socket whose interface is gone */
		if (!flush_note(h, j)) { /* the error it is owed goes first */
			h->dropped[j]++;
			h->dropped_total++;
			continue;
		}
		ssize_t n = send(h->fds[j], m, sizeof *m, MSG_DONTWAIT | MSG_NOSIGNAL);
		if (n != (ssize_t)sizeof *m) {
			h->dropped[j]++;
			h->dropped_total++;
		}
	}
}

void can_hub_inject(struct can_hub *h, const struct can_frame *f)
{
	struct can_hub_msg m = { .frame = *f };
	relay(h, -1, &m);
}

int can_hub_run(struct can_hub *h, int timeout_ms)
{
	int64_t deadline = mono_ns() + (int64_t)timeout_ms * 1000000;
	for (;;) {
		apply_requests(h);
		struct pollfd pf[CAN_HUB_MAX_CLIENTS + 1];
		pf[0] = (struct pollfd){ .fd = h->listen_fd, .events = POLLIN };
		for (int i = 0; i < h->nclients; i++)
			pf[i + 1] = (struct pollfd){ .fd = h->fds[i],
						     .events = (short)(POLLIN | (h->pending_err[i] ? POLLOUT : 0)) };
		int64_t now = mono_ns(), left = deadline - now;
		for (int i = 0; i < h->nclients; i++) /* a retirement due sooner */
			if (h->gone_ns[i] && h->gone_ns[i] - now < left)
				left = h->gone_ns[i] - now;
		if (left < 0)
			left = 0;
		int rc = poll(pf, (nfds_t)h->nclients + 1, (int)((left + 999999) / 1000000));
		if (rc < 0) {
			if (errno == EINTR)
				continue;
			return -errno;
		}
		if (rc == 0) {
			if (mono_ns() >= deadline)
				return 0;
			continue; /* a retirement fell due */
		}
		/* clients first, from the last so drop_client keeps indices valid */
		for (int i = h->nclients - 1; i >= 0; i--) {
			if (!(pf[i + 1].revents & (POLLIN | POLLHUP | POLLERR)))
				continue;
			struct can_hub_msg m;
			ssize_t n = recv(h->fds[i], &m, sizeof m, MSG_DONTWAIT);
			if (n == (ssize_t)sizeof m && !h->gone_ns[i])
				relay(h, i, &m); /* a gone interface's socket sends nothing */
			else if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR))
				drop_client(h, i);
			/* a short message is not a frame: ignored */
		}
		if (pf[0].revents & POLLIN) {
			int fd = accept4(h->listen_fd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC);
			if (fd >= 0) {
				if (h->nclients == CAN_HUB_MAX_CLIENTS) {
					close(fd);
					h->refused_clients++;
				} else {
					h->dropped[h->nclients] = 0;
					h->pending_err[h->nclients] = 0;
					h->gone_ns[h->nclients] = 0;
					h->fds[h->nclients] = fd;
					__atomic_store_n(&h->nclients, h->nclients + 1,
							 __ATOMIC_RELAXED);
					if (h->down) /* bound to a down interface */
						note(h, h->nclients - 1, ENETDOWN);
				}
			}
		}
		if (mono_ns() >= deadline)
			return 0;
	}
}

int can_hub_clients(const struct can_hub *h)
{
	return __atomic_load_n(&h->nclients, __ATOMIC_RELAXED);
}

void can_hub_close(struct can_hub *h)
{
	for (int i = 0; i < h->nclients; i++)
		close(h->fds[i]);
	h->nclients = 0;
	if (h->listen_fd >= 0) {
		close(h->listen_fd);
		if (unlink(h->path) < 0 && errno != ENOENT)
			fprintf(stderr, "CAN hub %s: cannot remove its socket: %s\n", h->path,
				strerror(errno));
	}
	h->listen_fd = -1;
	if (h->lock_fd >= 0)
		unlock(h->path, h->lock_fd);
	h->lock_fd = -1;
}
