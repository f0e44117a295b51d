/*
 * rigtune_exec.h - running the rigtune program from a test: a child with
 * its stdout and stderr captured, an optional RIGTUNE_GNUPLOT, a deadline.
 * Shared by the program's tests (test_rigtune_cli, test_rigtune_outputs).
 *
 * Invariants
 *  - The captured text is NUL-terminated and cut at cap - 1 bytes; the
 *    scratch files it went through (in the caller's directory) are removed.
 *  - A child that is killed, crashes or outlives the deadline (120 s) fails
 *    the test; otherwise its exit status is returned.
 */
#ifndef RTRIG_TESTS_RIGTUNE_RIGTUNE_EXEC_H
#define RTRIG_TESTS_RIGTUNE_RIGTUNE_EXEC_H

#include <stddef.h>

/* Runs bin with args (NULL-terminated, at most 30) from the current
 * directory; gnuplot, when not NULL, is set as RIGTUNE_GNUPLOT. Its stdout
 * goes to out and its stderr to err (cap bytes each), through files in dir.
 * Returns the exit status. */
int rx_run(const char *bin, const char *dir, const char *gnuplot, const char *const *args,
	   char *out, char *err, size_t cap);

#endif
