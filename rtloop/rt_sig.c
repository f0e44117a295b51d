/*
 * rt_sig.c - stop signals through a signalfd (see rt_sig.h).
 */
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include "rtloop/rt_sig.h"

int rt_sig_open(const char *prog)
{
	return rt_sig_open_with(prog, 0);
}

int rt_sig_open_with(const char *prog, int extra)
{
	sigset_t set;
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	if (extra > 0 && sigaddset(&set, extra) < 0) {
		fprintf(stderr, "%s: signal %d: %s\n", prog, extra, strerror(errno));
		return -1;
	}
	int rc = pthread_sigmask(SIG_BLOCK, &set, NULL);
	if (rc != 0) {
		fprintf(stderr, "%s: blocking SIGTERM/SIGINT%s%s: %s\n", prog, extra > 0 ? "/" : "",
			extra > 0 ? strsignal(extra) : "", strerror(rc));
		return -1;
	}
	int fd = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
	if (fd < 0) {
		fprintf(stderr, "%s: signalfd: %s\n", prog, strerror(errno));
		return -1;
	}
	if (signal(SIGPIPE, SIG_IGN) == SIG_ERR) {
		fprintf(stderr, "%s: ignoring SIGPIPE: %s\n", prog, strerror(errno));
		close(fd);
		return -1;
	}
	return fd;
}

int rt_sig_read(int fd)
{
	int n = 0, signo;
	while (rt_sig_next(fd, &signo) == 1)
		n++;
	return n;
}

int rt_sig_next(int fd, int *signo)
{
	struct signalfd_siginfo si;
	ssize_t r = read(fd, &si, sizeof si);
	if (r == (ssize_t)sizeof si) {
		*signo = (int)si.ssi_signo;
		return 1;
	}
	if (r < 0 && (errno == EAGAIN || errno == EINTR))
		return 0;
	if (r >= 0)
		errno = EIO; /* a short read from a signalfd: not a signal */
	return -1;
}
