/*
 * rt_sig.h - the signals of rtrig's daemons as a file descriptor: SIGTERM
 * and SIGINT (stop), and one more a daemon asks for (loadcelld: SIGUSR1,
 * tare), blocked in every thread (call before creating any) and delivered
 * through a non-blocking signalfd that the main loop polls; SIGPIPE ignored
 * (a peer that goes away is an error return, not a death).
 */
#ifndef RTRIG_RTLOOP_RT_SIG_H
#define RTRIG_RTLOOP_RT_SIG_H

/* The signalfd, or -1 with the reason printed as "prog: ...". */
int rt_sig_open(const char *prog);

/* The same with one more signal (extra > 0) delivered through it. */
int rt_sig_open_with(const char *prog, int extra);

/* The next pending signal: 1 with *signo, 0 when none is pending, -1 on a
 * read error (errno set). */
int rt_sig_next(int fd, int *signo);

/* Reads every pending signal; returns how many stop signals arrived. */
int rt_sig_read(int fd);

#endif
