/*
 * sock_server.c - control-socket transport: listener, authorisation at
 * accept, line framing, ordered replies (see sock_server.h).
 */
#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "rtloop/sock_server.h"

/* Closes the connection. A busy slot stays reserved (busy, user kept)
 * until its reply comes, so a late verdict never reaches a new client. */
static void client_close(struct sock_client *c)
{
	if (c->fd >= 0)
		close(c->fd);
	c->fd = -1;
	c->nin = c->nout = 0;
	c->discarding = c->eof = false;
}

/* Writes what it can of the reply buffer; drops the client on an error. */
static void flush(struct sock_client *c)
{
	while (c->fd >= 0 && c->nout) {
		ssize_t w = send(c->fd, c->out, c->nout, MSG_NOSIGNAL | MSG_DONTWAIT);
		if (w < 0) {
			if (errno == EINTR)
				continue;
			if (errno != EAGAIN && errno != EWOULDBLOCK)
				client_close(c); /* EPIPE, ECONNRESET: the peer went away */
			return;
		}
		memmove(c->out, c->out + w, c->nout - (size_t)w);
		c->nout -= (size_t)w;
	}
	if (c->fd >= 0 && c->eof && !c->busy && c->nout == 0)
		client_close(c);
}

void sock_client_reply(struct sock_server *s, struct sock_client *c, const char *text)
{
	(void)s;
	c->busy = false;
	c->user = NULL;
	if (c->fd < 0)
		return;
	size_t n = strlen(text);
	if (c->nout + n + 1 > sizeof c->out) {
		client_close(c); /* it does not read its replies */
		return;
	}
	memcpy(c->out + c->nout, text, n);
	c->out[c->nout + n] = '\n';
	c->nout += n + 1;
	flush(c);
}

static int unix_addr(struct sockaddr_un *a, const char *path)
{
	memset(a, 0, sizeof *a);
	a->sun_family = AF_UNIX;
	if (strlen(path) >= sizeof a->sun_path)
		return -1;
	memcpy(a->sun_path, path, strlen(path) + 1);
	return 0;
}

/* An existing file at path: refuse a live listener or a non-socket,
 * remove a stale socket. */
static int clear_stale(const char *path, char err[SOCK_ERR_MAX])
{
	struct stat st;
	if (lstat(path, &st) < 0)
		return errno == ENOENT ? 0 : (snprintf(err, SOCK_ERR_MAX, "%s: %s", path, strerror(errno)), -1);
	if (!S_ISSOCK(st.st_mode)) {
		snprintf(err, SOCK_ERR_MAX,
			 "%s exists and is not a socket: remove it or change rtloop.socket_path", path);
		return -1;
	}
	int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
	if (fd < 0) {
		snprintf(err, SOCK_ERR_MAX, "socket: %s", strerror(errno));
		return -1;
	}
	struct sockaddr_un a;
	unix_addr(&a, path);
	int rc = connect(fd, (struct sockaddr *)&a, sizeof a);
	int e = errno;
	close(fd);
	if (rc == 0) {
		snprintf(err, SOCK_ERR_MAX,
			 "%s: another process is listening on it (a second rtloop?): stop it or "
			 "change rtloop.socket_path",
			 path);
		return -1;
	}
	if (e != ECONNREFUSED) {
		snprintf(err, SOCK_ERR_MAX, "%s: probing the old socket: %s", path, strerror(e));
		return -1;
	}
	if (unlink(path) < 0) {
		snprintf(err, SOCK_ERR_MAX, "%s: removing the stale socket: %s", path, strerror(errno));
		return -1;
	}
	return 0;
}

void sock_server_init(struct sock_server *s)
{
	memset(s, 0, sizeof *s);
	s->lfd = -1;
	for (int i = 0; i < SOCK_MAX_CLIENTS; i++)
		s->c[i].fd = -1;
}

int sock_server_open(struct sock_server *s, const char *path, int mode, gid_t group,
		     const char *group_name, sock_line_fn on_line, void *arg,
		     char err[SOCK_ERR_MAX])
{
	sock_server_init(s);
	s->group = group;
	snprintf(s->group_name, sizeof s->group_name, "%s", group_name ? group_name : "");
	s->on_line = on_line;
	s->arg = arg;
	struct sockaddr_un a;
	if (unix_addr(&a, path) < 0) {
		snprintf(err, SOCK_ERR_MAX, "%s: longer than %zu bytes", path, sizeof a.sun_path - 1);
		return -1;
	}
	char dir[sizeof s->path];
	snprintf(dir, sizeof dir, "%s", path);
	struct stat st;
	if (stat(dirname(dir), &st) < 0 || !S_ISDIR(st.st_mode)) {
		snprintf(err, SOCK_ERR_MAX,
			 "%s: directory %s %s: create it (systemd: RuntimeDirectory=rtrig) or change "
			 "rtloop.socket_path",
			 path, dir, errno == ENOENT ? "does not exist" : "is not usable");
		return -1;
	}
	if (clear_stale(path, err) < 0)
		return -1;
	s->lfd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
	if (s->lfd < 0) {
		snprintf(err, SOCK_ERR_MAX, "socket: %s", strerror(errno));
		return -1;
	}
	if (bind(s->lfd, (struct sockaddr *)&a, sizeof a) < 0) {
		snprintf(err, SOCK_ERR_MAX, "%s: bind: %s", path, strerror(errno));
		goto fail;
	}
	snprintf(s->path, sizeof s->path, "%s", path);
	if (chmod(path, (mode_t)mode) < 0) {
		snprintf(err, SOCK_ERR_MAX, "%s: chmod %04o: %s", path, mode, strerror(errno));
		goto fail;
	}
	if (group != (gid_t)-1 && chown(path, (uid_t)-1, group) < 0) {
		snprintf(err, SOCK_ERR_MAX, "%s: chown to group %s: %s (rtloop must be root or a "
			 "member of the group)", path, s->group_name, strerror(errno));
		goto fail;
	}
	if (listen(s->lfd, SOCK_MAX_CLIENTS) < 0) {
		snprintf(err, SOCK_ERR_MAX, "%s: listen: %s", path, strerror(errno));
		goto fail;
	}
	return 0;
fail:
	sock_server_close(s);
	return -1;
}

void sock_server_close(struct sock_server *s)
{
	for (int i = 0; i < SOCK_MAX_CLIENTS; i++) {
		client_close(&s->c[i]);
		s->c[i].busy = false;
		s->c[i].user = NULL;
	}
	if (s->lfd >= 0)
		close(s->lfd);
	s->lfd = -1;
	if (s->path[0] && unlink(s->path) < 0 && errno != ENOENT)
		fprintf(stderr, "rtloop: %s: cannot remove the socket: %s\n", s->path, strerror(errno));
	s->path[0] = '\0';
}

size_t sock_server_pollfds(const struct sock_server *s, struct pollfd *pfd)
{
	size_t n = 0;
	pfd[n++] = (struct pollfd){ .fd = s->lfd, .events = POLLIN };
	for (int i = 0; i < SOCK_MAX_CLIENTS; i++) {
		const struct sock_client *c = &s->c[i];
		short ev = 0;
		if (c->fd < 0)
			ev = 0;
		else {
			if (!c->eof && c->nin < sizeof c->in)
				ev |= POLLIN;
			if (c->nout)
				ev |= POLLOUT;
		}
		/* fd -1 is ignored by poll(); keeps pfd[1 + i] = client i */
		pfd[n++] = (struct pollfd){ .fd = c->fd, .events = ev };
	}
	return n;
}

static void accept_all(struct sock_server *s)
{
	for (;;) {
		int fd = accept4(s->lfd, NULL, NULL, SOCK_NONBLOCK | SOCK_CLOEXEC);
		if (fd < 0) {
			if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR &&
			    errno != ECONNABORTED)
				fprintf(stderr, "rtloop: control socket: accept: %s\n", strerror(errno));
			return;
		}
		char why[256];
		struct sock_peer peer;
		int ok = sock_peer_check(fd, s->group, s->group_name, &peer, why, sizeof why);
		struct sock_client *c = NULL;
		for (int i = 0; ok == 1 && i < SOCK_MAX_CLIENTS && !c; i++)
			if (s->c[i].fd < 0 && !s->c[i].busy)
				c = &s->c[i];
		if (ok == 1 && !c)
			snprintf(why, sizeof why, "busy: %d clients connected already", SOCK_MAX_CLIENTS);
		if (!c) {
			char line[300];
			int len = snprintf(line, sizeof line, "error %s\n", why);
			/* best effort: the peer may not read; a failure changes nothing */
			(void)!send(fd, line, (size_t)len, MSG_NOSIGNAL | MSG_DONTWAIT);
			if (ok != 1)
				fprintf(stderr, "rtloop: control socket: refused pid %d: %s\n",
					(int)peer.pid, why);
			close(fd);
			continue;
		}
		client_close(c);
		c->fd = fd;
		c->peer = peer;
		c->busy = false;
		c->user = NULL;
	}
}

/* Hands complete lines to the callback while the client is not busy. */
static void process_lines(struct sock_server *s, struct sock_client *c)
{
	while (c->fd >= 0 && !c->busy) {
		char *nl = memchr(c->in, '\n', c->nin);
		if (c->discarding) {
			if (!nl) {
				c->nin = 0;
				return;
			}
			size_t drop = (size_t)(nl - c->in) + 1;
			memmove(c->in, c->in + drop, c->nin - drop);
			c->nin -= drop;
			c->discarding = false;
			continue;
		}
		if (!nl) {
			if (c->nin == sizeof c->in) { /* no LF within the limit */
				char msg[96];
				snprintf(msg, sizeof msg,
					 "error request longer than %d bytes: one request per line",
					 SOCK_LINE_MAX);
				c->nin = 0;
				c->discarding = true;
				sock_client_reply(s, c, msg);
				continue;
			}
			return;
		}
		size_t len = (size_t)(nl - c->in);
		int pending = s->on_line(s->arg, c, c->in, len);
		if (c->fd < 0)
			return;
		memmove(c->in, nl + 1, c->nin - len - 1);
		c->nin -= len + 1;
		if (pending)
			c->busy = true;
	}
}

static void read_client(struct sock_client *c)
{
	while (c->fd >= 0 && c->nin < sizeof c->in) {
		ssize_t r = recv(c->fd, c->in + c->nin, sizeof c->in - c->nin, MSG_DONTWAIT);
		if (r > 0) {
			c->nin += (size_t)r;
			continue;
		}
		if (r == 0) {
			c->eof = true;
			return;
		}
		if (errno == EINTR)
			continue;
		if (errno != EAGAIN && errno != EWOULDBLOCK)
			client_close(c);
		return;
	}
}

void sock_server_service(struct sock_server *s, const struct pollfd *pfd, size_t n)
{
	if (n > 0 && (pfd[0].revents & POLLIN))
		accept_all(s);
	for (int i = 0; i < SOCK_MAX_CLIENTS; i++) {
		struct sock_client *c = &s->c[i];
		short rev = (size_t)(1 + i) < n && pfd[1 + i].fd == c->fd ? pfd[1 + i].revents : 0;
		if (c->fd < 0)
			continue;
		if (rev & POLLIN)
			read_client(c);
		if (rev & (POLLERR | POLLNVAL)) {
			client_close(c);
			continue;
		}
		if ((rev & POLLHUP) && !(rev & POLLIN))
			c->eof = true;
		process_lines(s, c);
		flush(c);
	}
}
