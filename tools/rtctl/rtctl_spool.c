/*
 * rtctl_spool.c - the recorder's output file on a writer thread (the
 * contract in rtctl_spool.h).
 *
 * The stream is a glibc cookie stream whose write hook copies into the
 * current chunk; full chunks are linked onto a FIFO list under the mutex
 * and the condition variable `work` wakes the writer thread, which
 * unlinks one, write()s it outside the mutex and puts it on the free list;
 * `done` tells close that the writer has finished. The writer only ever
 * touches a chunk it has unlinked, so a chunk still on the list (the
 * tail) can take a partial chunk's bytes under the mutex. The mutex
 * orders every access to the list, the counters and the error, so no
 * other barrier is needed; the cancel eventfd only wakes the writer's
 * poll().
 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "tools/rtctl/rtctl_spool.h"

#define SPOOL_CHUNK (64 * 1024)          /* bytes a chunk holds */
#define SPOOL_HANDOFF_BYTES (16 * 1024)  /* a partial chunk this full goes at a handoff */
#define SPOOL_HANDOFF_NS 100000000LL     /* ... or one this old (the file trails by 0.1 s) */
#define SPOOL_FREE_MAX 64                /* chunks allocated at open, kept for reuse (4 MiB) */
#define SPOOL_ASK_NS 100000000LL         /* close asks give_up this often */
#define SPOOL_TELL_NS 2000000000LL       /* close says what still waits after this long */

struct chunk {
	struct chunk *next;
	size_t len;
	int64_t first_ns; /* when its first byte was printed */
	char data[SPOOL_CHUNK];
};

struct rtctl_spool {
	int fd, cancel_fd;
	FILE *f;
	pthread_t thread;
	char name[512];
	struct chunk *cur; /* being filled: the caller's thread only */
	/* under mu: */
	pthread_mutex_t mu;
	pthread_cond_t work, done_cv;
	struct chunk *head, *tail, *free;
	size_t nfree, waiting, max_waiting;
	bool closing, done;
	int err;
};

static int64_t now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

/* The first error stays (call with mu held). */
static void fail_locked(struct rtctl_spool *s, int e)
{
	if (!s->err)
		s->err = e;
}

/* Writes n bytes; a non-blocking file that is full is polled beside the
 * cancel event. 0, ECANCELED, or the write's errno. */
static int write_all(struct rtctl_spool *s, const char *p, size_t n)
{
	while (n) {
		ssize_t w = write(s->fd, p, n);
		if (w > 0) {
			p += w;
			n -= (size_t)w;
			continue;
		}
		if (w == 0)
			return EIO; /* a file or pipe never takes 0 of n > 0 */
		if (errno == EINTR)
			continue;
		if (errno != EAGAIN)
			return errno;
		struct pollfd pf[2] = { { .fd = s->fd, .events = POLLOUT },
					{ .fd = s->cancel_fd, .events = POLLIN } };
		if (poll(pf, 2, -1) < 0 && errno != EINTR)
			return errno;
		if (pf[1].revents & POLLIN)
			return ECANCELED;
	}
	return 0;
}

static void *writer(void *arg)
{
	struct rtctl_spool *s = arg;
	pthread_mutex_lock(&s->mu);
	for (;;) {
		while (!s->head && !s->closing)
			pthread_cond_wait(&s->work, &s->mu);
		struct chunk *c = s->head;
		if (!c)
			break; /* closing, and everything written */
		s->head = c->next;
		if (!s->head)
			s->tail = NULL;
		bool failed = s->err != 0;
		pthread_mutex_unlock(&s->mu);
		int e = failed ? 0 : write_all(s, c->data, c->len); /* after an error: a prefix */
		pthread_mutex_lock(&s->mu);
		if (e)
			fail_locked(s, e);
		s->waiting -= c->len;
		if (s->nfree < SPOOL_FREE_MAX) {
			c->next = s->free;
			s->free = c;
			s->nfree++;
		} else {
			free(c);
		}
	}
	s->done = true;
	pthread_cond_broadcast(&s->done_cv);
	pthread_mutex_unlock(&s->mu);
	return NULL;
}

/* Gives the current chunk to the writer: appended to the last chunk
 * waiting when it fits (the current chunk is then kept, emptied), else
 * linked after it. */
static void hand_over(struct rtctl_spool *s)
{
	struct chunk *c = s->cur;
	pthread_mutex_lock(&s->mu);
	if (s->tail && s->tail->len + c->len <= SPOOL_CHUNK) {
		memcpy(s->tail->data + s->tail->len, c->data, c->len);
		s->tail->len += c->len;
	} else {
		s->cur = NULL;
		c->next = NULL;
		if (s->tail)
			s->tail->next = c;
		else
			s->head = c;
		s->tail = c;
	}
	s->waiting += c->len;
	if (s->waiting > s->max_waiting)
		s->max_waiting = s->waiting;
	if (s->cur)
		s->cur->len = 0;
	pthread_cond_signal(&s->work);
	pthread_mutex_unlock(&s->mu);
}

/* glibc's contract: all n bytes, or 0 on an error (the stream's error
 * flag is then set). */
static ssize_t cookie_write(void *cookie, const char *buf, size_t n)
{
	struct rtctl_spool *s = cookie;
	pthread_mutex_lock(&s->mu);
	bool failed = s->err != 0;
	pthread_mutex_unlock(&s->mu);
	if (failed)
		return (ssize_t)n; /* nothing more reaches the file: no need to keep it */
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
				/* the file ends at the bytes before these (a prefix) */
				pthread_mutex_lock(&s->mu);
				fail_locked(s, ENOMEM);
				pthread_mutex_unlock(&s->mu);
				errno = ENOMEM;
				return 0;
			}
			c->len = 0;
			s->cur = c;
		}
		if (s->cur->len == 0)
			s->cur->first_ns = now_ns();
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

static void free_chunks(struct rtctl_spool *s)
{
	free(s->cur);
	for (struct chunk *c = s->free, *n; c; c = n) {
		n = c->next;
		free(c);
	}
}

struct rtctl_spool *rtctl_spool_open(const char *path, const char *name)
{
	struct rtctl_spool *s = calloc(1, sizeof *s);
	if (!s)
		return NULL;
	s->fd = s->cancel_fd = -1;
	snprintf(s->name, sizeof s->name, "%s", name);
	pthread_condattr_t ca;
	int e = pthread_mutex_init(&s->mu, NULL);
	if (e) {
		free(s);
		errno = e;
		return NULL;
	}
	if ((e = pthread_condattr_init(&ca)) ||
	    (e = pthread_condattr_setclock(&ca, CLOCK_MONOTONIC)) ||
	    (e = pthread_cond_init(&s->work, NULL))) {
		pthread_mutex_destroy(&s->mu);
		free(s);
		errno = e;
		return NULL;
	}
	if ((e = pthread_cond_init(&s->done_cv, &ca))) {
		pthread_cond_destroy(&s->work);
		pthread_mutex_destroy(&s->mu);
		free(s);
		errno = e;
		return NULL;
	}
	pthread_condattr_destroy(&ca);
	/* the free list filled and touched now: a disk a few MiB behind
	 * costs no allocation and no growth */
	for (; s->nfree < SPOOL_FREE_MAX; s->nfree++) {
		struct chunk *c = malloc(sizeof *c);
		if (!c) {
			errno = ENOMEM;
			goto fail;
		}
		memset(c, 0, sizeof *c);
		c->next = s->free;
		s->free = c;
	}
	s->fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
	if (s->fd < 0)
		goto fail;
	/* after the open (a FIFO's open waits for its reader): a full pipe
	 * then makes write() return, and the writer polls it beside the
	 * cancel event (no effect on a regular file) */
	int fl = fcntl(s->fd, F_GETFL);
	if (fl < 0 || fcntl(s->fd, F_SETFL, fl | O_NONBLOCK) < 0)
		goto fail;
	s->cancel_fd = eventfd(0, EFD_CLOEXEC);
	if (s->cancel_fd < 0)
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
			pthread_cond_signal(&s->work);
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
	if (s->cancel_fd >= 0)
		close(s->cancel_fd);
	if (s->fd >= 0)
		close(s->fd);
	pthread_cond_destroy(&s->done_cv);
	pthread_cond_destroy(&s->work);
	pthread_mutex_destroy(&s->mu);
	free_chunks(s);
	free(s);
	errno = e;
	return NULL;
}

FILE *rtctl_spool_file(struct rtctl_spool *s)
{
	return s->f;
}

int rtctl_spool_error(struct rtctl_spool *s)
{
	pthread_mutex_lock(&s->mu);
	int e = s->err;
	pthread_mutex_unlock(&s->mu);
	return e;
}

int rtctl_spool_handoff(struct rtctl_spool *s)
{
	if (fflush(s->f) != 0)
		return -1;
	if (s->cur && s->cur->len &&
	    (s->cur->len >= SPOOL_HANDOFF_BYTES || now_ns() - s->cur->first_ns >= SPOOL_HANDOFF_NS))
		hand_over(s);
	return rtctl_spool_error(s) ? -1 : 0;
}

void rtctl_spool_bytes(struct rtctl_spool *s, size_t *waiting, size_t *most)
{
	pthread_mutex_lock(&s->mu);
	*waiting = s->waiting;
	*most = s->max_waiting;
	pthread_mutex_unlock(&s->mu);
}

/* Waits for the writer to finish, asking give_up; true when it said yes
 * (mu is held on entry and on return). */
static bool wait_done(struct rtctl_spool *s, bool (*give_up)(void))
{
	int64_t t0 = now_ns();
	bool told = false;
	while (!s->done) {
		struct timespec ts;
		clock_gettime(CLOCK_MONOTONIC, &ts);
		int64_t at = (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec + SPOOL_ASK_NS;
		ts.tv_sec = (time_t)(at / 1000000000LL);
		ts.tv_nsec = (long)(at % 1000000000LL);
		pthread_cond_timedwait(&s->done_cv, &s->mu, &ts);
		if (s->done)
			break;
		size_t w = s->waiting;
		pthread_mutex_unlock(&s->mu);
		bool stop = give_up && give_up();
		if (!stop && !told && now_ns() - t0 >= SPOOL_TELL_NS) {
			fprintf(stderr, "rtctl record: %s: %zu bytes still waiting for the disk%s\n",
				s->name, w, give_up ? " (Ctrl-C gives up: the file then ends short)" : "");
			told = true;
		}
		pthread_mutex_lock(&s->mu);
		if (stop)
			return true;
	}
	return false;
}

int rtctl_spool_close(struct rtctl_spool *s, bool (*give_up)(void))
{
	int err = 0;
	if (fclose(s->f) != 0) { /* flushes into s->cur */
		err = rtctl_spool_error(s);
		if (!err)
			err = EIO;
	}
	if (s->cur && s->cur->len)
		hand_over(s);
	pthread_mutex_lock(&s->mu);
	s->closing = true;
	pthread_cond_signal(&s->work);
	bool abandoned = wait_done(s, give_up);
	size_t left = s->waiting;
	if (abandoned)
		fail_locked(s, ECANCELED); /* the writer stops at its current chunk */
	pthread_mutex_unlock(&s->mu);
	if (abandoned) {
		uint64_t one = 1;
		if (write(s->cancel_fd, &one, sizeof one) != (ssize_t)sizeof one)
			fprintf(stderr, "rtctl record: %s: cannot wake the writer: %s\n", s->name,
				strerror(errno));
		fprintf(stderr, "rtctl record: %s: gave up: %zu bytes not written, the file ends "
				"short\n", s->name, left);
		struct timespec ts;
		clock_gettime(CLOCK_REALTIME, &ts);
		ts.tv_sec += 1;
		int e = pthread_timedjoin_np(s->thread, NULL, &ts);
		if (e) {
			/* a write stuck in the kernel (a regular file on a dead
			 * server): the thread and s are left to the exit */
			fprintf(stderr, "rtctl record: %s: the write is stuck in the kernel (%s); "
					"left to the process's exit\n", s->name, strerror(e));
			pthread_detach(s->thread);
			return ECANCELED;
		}
	} else {
		int e = pthread_join(s->thread, NULL);
		if (e && !err)
			err = e;
	}
	if (!err)
		err = s->err; /* the writer has ended: no lock needed */
	struct stat st;
	if (fstat(s->fd, &st) != 0) {
		if (!err)
			err = errno;
	} else if (S_ISREG(st.st_mode) && !abandoned && fsync(s->fd) != 0 && !err) {
		err = errno;
	}
	if (close(s->fd) != 0 && !err)
		err = errno;
	if (close(s->cancel_fd) != 0 && !err)
		err = errno;
	free_chunks(s);
	pthread_cond_destroy(&s->done_cv);
	pthread_cond_destroy(&s->work);
	pthread_mutex_destroy(&s->mu);
	free(s);
	return err;
}
