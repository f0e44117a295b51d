/*
 * rtctl_spool.h - the recorder's output file, written by a thread of its
 * own, so that a write() that blocks (a slow or full disk, a stalled NFS
 * server, a pipe nobody reads) never stops the recorder draining the
 * rings.
 *
 * The recorder prints to an ordinary FILE (rtctl_spool_file()); its bytes
 * go into memory chunks, and rtctl_spool_handoff() passes the filled ones
 * (and a partial one that has waited long enough) to the writer thread,
 * which write()s them to the file in order.
 *
 * Invariants
 *  - The caller's thread never calls write() on the file: a handoff takes
 *    a mutex held only to link a chunk or to append a partial one to the
 *    last chunk waiting (at most a chunk's copy), never across a write().
 *  - Bytes reach the file in the order they were printed, each exactly
 *    once, up to the first error: after an error (the writer's, or memory
 *    for the caller's bytes) nothing more is written, so the file is a
 *    clean prefix, never one with a hole; the error is kept for
 *    rtctl_spool_error() and rtctl_spool_close().
 *  - Memory grows with what waits for the disk (nothing is dropped): the
 *    chunks waiting are each more than half full on average (a partial
 *    chunk is appended to the last one when it fits), so memory stays
 *    under twice the bytes waiting (rtctl_spool_bytes()) plus a chunk. SPOOL_FREE_MAX chunks
 *    (4 MiB) are allocated and touched at open and reused, so a disk that
 *    falls behind by less than 2 MiB costs no allocation and no growth.
 *  - Closing waits for the disk as long as it takes, unless give_up says
 *    so (the operator's Ctrl-C): a write blocked on a pipe, a FIFO or a
 *    terminal is then abandoned at once (the file is opened non-blocking
 *    and the writer polls it beside a cancel event); a write stuck in the
 *    kernel on a regular file cannot be interrupted, and its thread is
 *    left to the process's exit.
 *  - The thread takes no signal: the caller's SIGINT/SIGTERM handling
 *    stays on the caller's thread. It inherits the caller's scheduling
 *    (rtctl record --priority: SCHED_FIFO too).
 */
#ifndef RTRIG_TOOLS_RTCTL_RTCTL_SPOOL_H
#define RTRIG_TOOLS_RTCTL_RTCTL_SPOOL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

struct rtctl_spool;

/* Creates (truncates) path, 0666 less the umask, and starts the writer;
 * name is the file as messages show it (quoted by the caller). NULL with
 * errno set (the file's, or the thread's). */
struct rtctl_spool *rtctl_spool_open(const char *path, const char *name);

/* The stream to print to (fully buffered; owned by the spool). */
FILE *rtctl_spool_file(struct rtctl_spool *s);

/* Flushes the stream and hands the filled chunks, and the partial one
 * when it is old or large enough, to the writer. 0, or -1 when the spool
 * has failed (rtctl_spool_error() says why). */
int rtctl_spool_handoff(struct rtctl_spool *s);

/* The spool's first error (an errno: the writer's, or ENOMEM), or 0. */
int rtctl_spool_error(struct rtctl_spool *s);

/* Bytes handed over and not yet written, and the most there ever were. */
void rtctl_spool_bytes(struct rtctl_spool *s, size_t *waiting, size_t *most);

/* Flushes, waits for everything to be written (saying on stderr, after
 * 2 s, how much still waits), fsyncs (a regular file) and closes; frees
 * s. give_up (NULL: never) is asked every 0.1 s while it waits; when it
 * says yes, the rest is abandoned, said on stderr, and the result is
 * ECANCELED. 0, or an errno (the first error on the way). */
int rtctl_spool_close(struct rtctl_spool *s, bool (*give_up)(void));

#endif
