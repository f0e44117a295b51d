/*
 * tune_out.h - output files (CSV, gnuplot scripts): open, and close with
 * every write checked.
 *
 * Invariants
 *  - A file's writes are checked at close: ferror() (set by any failed
 *    fprintf/fputs on the stream) and the result of fclose() (which
 *    flushes); either failure is reported with the path and strerror.
 *  - Errors are sentences without a program prefix: "PATH: reason".
 */
#ifndef RTRIG_RIGTUNE_TUNE_OUT_H
#define RTRIG_RIGTUNE_TUNE_OUT_H

#include <stdio.h>

#include "tools/rigtune/tune_tf.h"

/* fopen(path, "w"); NULL with err. */
FILE *tune_out_open(const char *path, char err[TUNE_ERR_MAX]);

/* Closes f; 0, or -1 with err when a write or the close failed. */
int tune_out_close(FILE *f, const char *path, char err[TUNE_ERR_MAX]);

/* Flushes stdout and reports a failed write to it (0 or -1 with err). */
int tune_out_stdout_check(char err[TUNE_ERR_MAX]);

/* path = prefix + suffix; -1 with err when it does not fit. */
int tune_out_path(char *path, size_t size, const char *prefix, const char *suffix,
		  char err[TUNE_ERR_MAX]);

#endif
