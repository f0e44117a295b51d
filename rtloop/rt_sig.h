/*
 * rt_sig.h - the stop signals of rtrig's daemons as a file descriptor:
 * SIGTERM and SIGINT blocked in every thread (call before creating any)
 * and delivered through a non-blocking signalfd that the main loop polls;
 * SIGPIPE ignored (a peer that goes away is an error return, not a death).
 */
#ifndef RTRIG_RTLOOP_RT_SIG_H
#define RTRIG_RTLOOP_RT_SIG_H

/* The signalfd, or -1 with the reason printed as "prog: ...". */
int rt_sig_open(const char *prog);

/* Reads every pending signal; returns how many stop signals arrived. */
int rt_sig_read(int fd);

#endif
