/*
 * rf_testlib.h - helpers for rigfit's tests: temporary files named after
 * the test process, running a program and capturing its output and exit
 * status, and picking numbers out of rigfit's JSON.
 */
#ifndef RTRIG_TESTS_RIGFIT_RF_TESTLIB_H
#define RTRIG_TESTS_RIGFIT_RF_TESTLIB_H

#include <stddef.h>

/* "/tmp/<prog>.<pid>.<name>" in a static ring of buffers (valid for a
 * while: eight calls). The file is removed by rf_cleanup(). */
const char *rf_tmp(const char *name);
/* Writes text to rf_tmp(name); returns the path. */
const char *rf_write(const char *name, const char *text);
/* Removes every file rf_tmp() named. */
void rf_cleanup(void);

/* Runs cmd through the shell; stdout into *out (malloc'ed, NUL-ended),
 * stderr into *err (same). Returns the exit status, or -1 when the
 * command did not exit normally. */
int rf_run(const char *cmd, char **out, char **err);

/* The number after "key": in json (the first occurrence after `after`,
 * which may be NULL); fails the test when absent. */
double rf_json_num(const char *json, const char *after, const char *key);

#endif
