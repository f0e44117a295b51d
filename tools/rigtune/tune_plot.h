/*
 * tune_plot.h - the gnuplot driver: runs gnuplot as a child process on a
 * generated script file (kept beside the PNG so a user can edit and rerun
 * it).
 *
 * The program is "gnuplot" from PATH, or $RIGTUNE_GNUPLOT when set.
 *
 * Invariants
 *  - fork, exec, pipe, read and waitpid are each checked; EINTR is retried.
 *  - An exec failure is reported through a close-on-exec pipe, so a
 *    missing gnuplot is told apart from gnuplot failing on the script:
 *    "gnuplot not found (install gnuplot-nox); the CSV data is written".
 *  - The child inherits stderr (gnuplot's own messages reach the user) and
 *    reads nothing from rigtune's stdin (it gets /dev/null).
 */
#ifndef RTRIG_RIGTUNE_TUNE_PLOT_H
#define RTRIG_RIGTUNE_TUNE_PLOT_H

#include <stdbool.h>
#include <stdio.h>

#include "tools/rigtune/tune_tf.h"

/* Runs gnuplot on script_path. 0, or -1 with err. */
int tune_plot_exec(const char *script_path, char err[TUNE_ERR_MAX]);

/* True when path can go inside a gnuplot single-quoted string. */
bool tune_plot_path_ok(const char *path);

/* The common preamble: PNG terminal (pngcairo), output file, grid. */
void tune_plot_preamble(FILE *f, const char *png_path, int width_px, int height_px);

#endif
