/*
 * json_min.h - a minimal, strict JSON reader for tests: checks that a
 * document is valid JSON (RFC 8259) and finds values by a dotted path
 * ("recommended.k_n_s2_per_rad", array elements as "poles.0.re_per_s").
 *
 * Invariants
 *  - Read-only over the caller's text; no allocation; recursion depth
 *    bounded (JSON_MIN_DEPTH).
 *  - A lookup of a path that does not exist, or of the wrong type, fails
 *    rather than guessing.
 */
#ifndef RTRIG_TESTS_RIGTUNE_JSON_MIN_H
#define RTRIG_TESTS_RIGTUNE_JSON_MIN_H

#include <stdbool.h>

#define JSON_MIN_DEPTH 64

/* True when text is one valid JSON value (with surrounding whitespace). */
bool json_valid(const char *text);

/* The number at path: true and *v set, false when absent or not a number. */
bool json_number(const char *text, const char *path, double *v);

/* The boolean at path. */
bool json_bool(const char *text, const char *path, bool *v);

/* True when path exists and holds null. */
bool json_is_null(const char *text, const char *path);

/* Copies the string at path (unescaped only for \" and \\) into buf. */
bool json_string(const char *text, const char *path, char *buf, unsigned size);

#endif
