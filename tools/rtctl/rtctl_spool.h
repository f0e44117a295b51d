/*
 * rtctl_spool.h - the recorder's output file, written by a thread of its
 * own, so that a write() that blocks (a slow or full disk, a stalled NFS
 * server, a pipe nobody reads) never stops the recorder draining the
 * rings.
 *
 * The recorder prints to an ordinary FILE (rtctl_spool_file()); its bytes
 * go into memory chunks, and rtctl_spool_handoff() passes the filled ones
 * (and one that has waited long enough) to the writer thread, which
 * write()s them to the file in order.
 *
 * Invariants
 *  - The caller's thread never calls write() on the file: a handoff takes
 *    a mutex held only to link or unlink a chunk, never across a write().
 *  - Bytes reach the file in the order they were printed, each exactly
 *    once; on the first write error the thread stops writing (the file
 *    would have a hole) and the error is kept for rtctl_spool_error() and
 *    rtctl_spool_close().
 *  - Memory grows with what waits for the disk (nothing is dropped); the
 *    most bytes that waited is reported by rtctl_spool_max_waiting().
 *    SPOOL_FREE_MAX chunks (4 MiB) are allocated and touched at open and
 *    reused, so a disk that falls behind by less than that costs no
 *    allocation and no growth of the process.
 *  - The thread takes no signal: the caller's SIGINT/SIGTERM handling
 *    stays on the caller's thread.
 */
#ifndef RTRIG_TOOLS_RTCTL_RTCTL_SPOOL_H
#define RTRIG_TOOLS_RTCTL_RTCTL_SPOOL_H

#include <stddef.h>
#include <stdio.h>

struct rtctl_spool;

/* Creates (truncates) path, 0666 less the umask, and starts the writer.
 * NULL with errno set (the file's, or the thread's). */
struct rtctl_spool *rtctl_spool_open(const char *path);

/* The stream to print to (fully buffered; owned by the spool). */
FILE *rtctl_spool_file(struct rtctl_spool *s);

/* Flushes the stream and hands the filled chunks, and the partial one
 * when it is old or large enough, to the writer. 0, or -1 with errno
 * (out of memory). */
int rtctl_spool_handoff(struct rtctl_spool *s);

/* The writer thread's first write error (an errno), or 0. */
int rtctl_spool_error(struct rtctl_spool *s);

/* Bytes handed over and not yet written; the most there ever were. */
size_t rtctl_spool_waiting(struct rtctl_spool *s);
size_t rtctl_spool_max_waiting(struct rtctl_spool *s);

/* Flushes, waits for everything to be written, fsyncs (a regular file)
 * and closes; frees s. 0, or an errno (the first error on the way). */
int rtctl_spool_close(struct rtctl_spool *s);

#endif
