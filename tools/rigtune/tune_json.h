/*
 * tune_json.h - a small streaming JSON writer for rigtune's --json output.
 *
 * Invariants
 *  - Output is valid JSON (RFC 8259) whatever the values: strings are
 *    escaped, and non-finite numbers (JSON has none) are written as null,
 *    which rigtune's documentation reads as "none / infinite".
 *  - Nesting is tracked (at most TUNE_JSON_DEPTH levels); keys are given
 *    inside objects and NULL inside arrays.
 *  - Write errors are not checked per call: the caller checks the stream
 *    once at the end (ferror, fclose or fflush), which catches every
 *    failed write of the stream.
 */
#ifndef RTRIG_RIGTUNE_TUNE_JSON_H
#define RTRIG_RIGTUNE_TUNE_JSON_H

#include <stdbool.h>
#include <stdio.h>

#define TUNE_JSON_DEPTH 16

struct tune_json {
	FILE *f;
	int depth;
	bool has_items[TUNE_JSON_DEPTH];
	char closer[TUNE_JSON_DEPTH]; /* '}' or ']' of each open level */
};

/* Starts the top-level object. */
void tune_json_begin(struct tune_json *j, FILE *f);
/* Closes it (and anything left open) and ends the line. */
void tune_json_end(struct tune_json *j);

void tune_json_obj(struct tune_json *j, const char *key);
void tune_json_obj_end(struct tune_json *j);
void tune_json_arr(struct tune_json *j, const char *key);
void tune_json_arr_end(struct tune_json *j);

void tune_json_num(struct tune_json *j, const char *key, double v);
void tune_json_int(struct tune_json *j, const char *key, long v);
void tune_json_bool(struct tune_json *j, const char *key, bool v);
void tune_json_str(struct tune_json *j, const char *key, const char *s);
void tune_json_null(struct tune_json *j, const char *key);

#endif
