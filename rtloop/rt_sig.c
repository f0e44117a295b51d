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
	sigset_t set;
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	int rc = pthread_sigmask(SIG_BLOCK, &set, NULL);
	if (rc != 0) {
		fprintf(stderr, "%s: blocking SIGTERM/SIGINT: %s\n", prog, strerror(rc));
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
	struct signalfd_siginfo si;
	int n = 0;
	while (read(fd, &si, sizeof si) == (ssize_t)sizeof si)
		n++;
	return n;
}
