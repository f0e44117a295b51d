/*
 * rtctl_spool.c - the recorder's output file on a writer thread (the
 * contract in rtctl_spool.h).
 *
 * The stream is a glibc cookie stream whose write hook copies into the
 * current chunk; full chunks are linked onto a FIFO list under the mutex
 * and the condition variable wakes the writer thread, which unlinks one,
 * write()s it outside the mutex and puts it on the free list. The mutex
 * orders every access to the list, the counters and the error, so no
 * other barrier is needed.
 */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "tools/rtctl/rtctl_spool.h"

#define SPOOL_CHUNK (64 * 1024)          /* bytes a chunk holds */
#define SPOOL_HANDOFF_BYTES (16 * 1024)  /* a partial chunk this full goes at a handoff */
#define SPOOL_HANDOFF_NS 100000000LL     /* ... or one this old (the file trails by 0.1 s) */
#define SPOOL_FREE_MAX 64                /* chunks allocated at open, kept for reuse (4 MiB) */

struct chunk {
	struct chunk *next;
	size_t len;
	int64_t first_ns; /* when its first byte was printed */
	char data[SPOOL_CHUNK];
};

struct rtctl_spool {
	int fd;
	FILE *f;
	pthread_t thread;
	struct chunk *cur; /* being filled: the caller's thread only */
	/* under mu: */
	pthread_mutex_t mu;
	pthread_cond_t cv;
	struct chunk *head, *tail, *free;
	size_t nfree, waiting, max_waiting;
	bool closing;
	int err;
};

static int64_t now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static int write_all(int fd, const char *p, size_t n)
{
	while (n) {
		ssize_t w = write(fd, p, n);
		if (w < 0) {
			if (errno == EINTR)
				continue;
			return errno;
		}
		if (w == 0)
			return EIO; /* a regular file or pipe never takes 0 of n > 0 */
		p += w;
		n -= (size_t)w;
	}
	return 0;
}

static void *writer(void *arg)
{
	struct rtctl_spool *s = arg;
	pthread_mutex_lock(&s->mu);
	for (;;) {
		while (!s->head && !s->closing)
			pthread_cond_wait(&s->cv, &s->mu);
		struct chunk *c = s->head;
		if (!c)
			break; /* closing, and everything written */
		s->head = c->next;
		if (!s->head)
			s->tail = NULL;
		bool failed = s->err != 0;
		pthread_mutex_unlock(&s->mu);
		int e = failed ? 0 : write_all(s->fd, c->data, c->len);
		pthread_mutex_lock(&s->mu);
		if (e && !s->err)
			s->err = e;
		s->waiting -= c->len;
		if (s->nfree < SPOOL_FREE_MAX) {
			c->next = s->free;
			s->free = c;
			s->nfree++;
		} else {
			free(c);
		}
	}
	pthread_mutex_unlock(&s->mu);
	return NULL;
}

/* Links the current chunk onto the list for the writer. */
static void hand_over(struct rtctl_spool *s)
{
	struct chunk *c = s->cur;
	s->cur = NULL;
	c->next = NULL;
	pthread_mutex_lock(&s->mu);
	if (s->tail)
		s->tail->next = c;
	else
		s->head = c;
	s->tail = c;
	s->waiting += c->len;
	if (s->waiting > s->max_waiting)
		s->max_waiting = s->waiting;
	pthread_cond_signal(&s->cv);
	pthread_mutex_unlock(&s->mu);
}

static ssize_t cookie_write(void *cookie, const char *buf, size_t n)
{
	struct rtctl_spool *s = cookie;
	size_t done = 0;
	while (done < n) {
		if (!s->cur) {
			pthread_mutex_lock(&s->mu);
			struct chunk *c = s->free;
			if (c) {
				s->free = c->next;
				s->nfree--;
			}
			pthread_mutex_unlock(&s->mu);
			if (!c && !(c = malloc(sizeof *c))) {
				errno = ENOMEM;
				return done ? (ssize_t)done : -1;
			}
			c->len = 0;
			c->first_ns = now_ns();
			s->cur = c;
		}
		size_t k = SPOOL_CHUNK - s->cur->len;
		if (k > n - done)
			k = n - done;
		memcpy(s->cur->data + s->cur->len, buf + done, k);
		s->cur->len += k;
		done += k;
		if (s->cur->len == SPOOL_CHUNK)
			hand_over(s);
	}
	return (ssize_t)done;
}

struct rtctl_spool *rtctl_spool_open(const char *path)
{
	struct rtctl_spool *s = calloc(1, sizeof *s);
	if (!s)
		return NULL;
	int e = pthread_mutex_init(&s->mu, NULL);
	if (e) {
		free(s);
		errno = e;
		return NULL;
	}
	if ((e = pthread_cond_init(&s->cv, NULL))) {
		pthread_mutex_destroy(&s->mu);
		free(s);
		errno = e;
		return NULL;
	}
	/* the free list filled and touched now: a disk up to SPOOL_FREE_MAX
	 * chunks behind costs no allocation and no growth */
	for (; s->nfree < SPOOL_FREE_MAX; s->nfree++) {
		struct chunk *c = malloc(sizeof *c);
		if (!c) {
			errno = ENOMEM;
			s->fd = -1;
			goto fail;
		}
		memset(c, 0, sizeof *c);
		c->next = s->free;
		s->free = c;
	}
	s->fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
	if (s->fd < 0)
		goto fail;
	cookie_io_functions_t io = { .write = cookie_write };
	s->f = fopencookie(s, "w", io);
	if (!s->f)
		goto fail;
	sigset_t all, old;
	sigfillset(&all);
	if ((e = pthread_sigmask(SIG_SETMASK, &all, &old))) { /* the thread takes no signal */
		errno = e;
		goto fail;
	}
	e = pthread_create(&s->thread, NULL, writer, s);
	int e2 = pthread_sigmask(SIG_SETMASK, &old, NULL);
	if (e || e2) {
		if (!e) { /* the thread runs: stop it before failing */
			pthread_mutex_lock(&s->mu);
			s->closing = true;
			pthread_cond_signal(&s->cv);
			pthread_mutex_unlock(&s->mu);
			pthread_join(s->thread, NULL);
		}
		errno = e ? e : e2;
		goto fail;
	}
	return s;
fail:
	e = errno;
	if (s->f && fclose(s->f) != 0 && !e)
		e = errno; /* nothing printed yet: it only frees the stream */
	if (s->fd >= 0)
		close(s->fd);
	pthread_cond_destroy(&s->cv);
	pthread_mutex_destroy(&s->mu);
	free(s->cur);
	for (struct chunk *c = s->free, *n; c; c = n) {
		n = c->next;
		free(c);
	}
	free(s);
	errno = e;
	return NULL;
}

FILE *rtctl_spool_file(struct rtctl_spool *s)
{
	return s->f;
}

int rtctl_spool_handoff(struct rtctl_spool *s)
{
	if (fflush(s->f) != 0)
		return -1;
	if (s->cur && s->cur->len &&
	    (s->cur->len >= SPOOL_HANDOFF_BYTES || now_ns() - s->cur->first_ns >= SPOOL_HANDOFF_NS))
		hand_over(s);
	return 0;
}

int rtctl_spool_error(struct rtctl_spool *s)
{
	pthread_mutex_lock(&s->mu);
	int e = s->err;
	pthread_mutex_unlock(&s->mu);
	return e;
}

size_t rtctl_spool_waiting(struct rtctl_spool *s)
{
	pthread_mutex_lock(&s->mu);
	size_t n = s->waiting;
	pthread_mutex_unlock(&s->mu);
	return n;
}

size_t rtctl_spool_max_waiting(struct rtctl_spool *s)
{
	pthread_mutex_lock(&s->mu);
	size_t n = s->max_waiting;
	pthread_mutex_unlock(&s->mu);
	return n;
}

int rtctl_spool_close(struct rtctl_spool *s)
{
	int err = 0;
	if (fclose(s->f) != 0) /* flushes into s->cur */
		err = errno;
	if (s->cur && s->cur->len)
		hand_over(s);
	pthread_mutex_lock(&s->mu);
	s->closing = true;
	pthread_cond_signal(&s->cv);
	pthread_mutex_unlock(&s->mu);
	int e = pthread_join(s->thread, NULL);
	if (e && !err)
		err = e;
	if (!err)
		err = s->err;
	struct stat st;
	if (fstat(s->fd, &st) != 0) {
		if (!err)
			err = errno;
	} else if (S_ISREG(st.st_mode) && fsync(s->fd) != 0 && !err) {
		err = errno;
	}
	if (close(s->fd) != 0 && !err)
		err = errno;
	free(s->cur);
	for (struct chunk *c = s->free, *n; c; c = n) {
		n = c->next;
		free(c);
	}
	pthread_cond_destroy(&s->cv);
	pthread_mutex_destroy(&s->mu);
	free(s);
	return err;
}
