/*
 * cfg.h - rtrig's configuration loader: INI files (parsed by inih) checked
 * against schema tables that each module declares for its own section.
 *
 * A schema is an array of struct cfg_key, each naming one key of one
 * section, its type, unit, inclusive range, default and where the parsed
 * value goes in the caller's struct. cfg_load() applies every default,
 * then the file, then any "section.key=value" overrides, and refuses with
 * "file:line: section.key: problem" (or "--set section.key: problem") on:
 * a syntax error, an unknown section or key, a duplicate key, a value of the
 * wrong type or out of range, a required key left unset, a line too long.
 *
 * Invariants
 *  - All or nothing: on failure the target struct holds defaults only for
 *    fields not yet parsed; callers must not start anything with it.
 *  - Every value is validated the same way whichever program loads it: all
 *    programs pass the full list of schemas they know (cfg_schema lists).
 *  - No allocation survives cfg_load(); the target struct owns its strings
 *    (fixed-size char arrays).
 *  - Only a regular file is read (a directory, device, FIFO or socket is
 *    refused before a byte is read, and opening one never blocks).
 *
 * The library: cfg.c (loading), cfg_value.c (one value, text <-> field),
 * cfg_write.c (cfg_write), cfg_explain.c (cfg_explain).
 */
#ifndef RTRIG_RTLOOP_CFG_H
#define RTRIG_RTLOOP_CFG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

enum cfg_type {
	CFG_DOUBLE, /* double; range [min, max] */
	CFG_INT,    /* int; range [min, max] */
	CFG_BOOL,   /* bool: true/false, yes/no, on/off, 1/0 */
	CFG_STRING, /* char[str_size]: non-empty unless min == 0 */
	CFG_ENUM,   /* int: index into choices (NULL-terminated names) */
};

struct cfg_key {
	const char *section;
	const char *key;
	enum cfg_type type;
	size_t offset;        /* of the field in the target struct */
	double min, max;      /* CFG_DOUBLE / CFG_INT range, inclusive */
	const char *def;      /* default, as it would be written; NULL = required */
	const char *unit;     /* SI unit of the value ("" for none) */
	const char *const *choices; /* CFG_ENUM only */
	size_t str_size;      /* CFG_STRING only: sizeof the char array */
	const char *doc;      /* one line for docs and --help */
};

/* One module's table. */
struct cfg_schema {
	const struct cfg_key *keys;
	size_t nkeys;
	void *target; /* the struct the keys' offsets refer to */
};

#define CFG_ERR_MAX 512

/*
 * Loads `path` (NULL: defaults and overrides only) into every schema's
 * target. overrides: nover strings "section.key=value" (from --set).
 * Returns 0, or -1 with err holding the message (no program prefix).
 */
int cfg_load(const char *path, const struct cfg_schema *schemas, size_t nschemas,
	     const char *const *overrides, size_t nover, char err[CFG_ERR_MAX]);

/* Applies only "section.key=value" changes to targets already loaded (live
 * parameter changes): same checks and messages as --set. 0 or -1. */
int cfg_apply(const struct cfg_schema *schemas, size_t nschemas, const char *const *overrides,
	      size_t nover, char err[CFG_ERR_MAX]);

/* The first line of `path` that sets section.key, or 0 (none, or the file
 * cannot be read). For messages about a file cfg_load() accepted. */
int cfg_line_of(const char *path, const char *section, const char *key);

/*
 * A cross-field problem `why` found after cfg_load() accepted the file,
 * naming keys as "section.key": writes "FILE:LINE: why" into err with the
 * line of the first named key the file sets, or "FILE: why" when the file
 * sets none of them or an override (ov) set it (path NULL: "(defaults)").
 */
void cfg_explain(char err[CFG_ERR_MAX], const char *path, const char *const *ov, size_t nov,
		 const char *why);

/* Applies only the defaults (tests, offline tools). 0 or -1 as above. */
int cfg_defaults(const struct cfg_schema *schemas, size_t nschemas, char err[CFG_ERR_MAX]);

/* Writes every key of the schemas as INI, with unit, range and doc as
 * comments, values taken from the targets (for `--dump-config`). */
void cfg_write(FILE *out, const struct cfg_schema *schemas, size_t nschemas);

/* True when a row of the schemas before key kj of schema si declares the
 * same section.key (programs share keys: each is written, or checked,
 * once). */
bool cfg_declared_before(const struct cfg_schema *schemas, size_t si, size_t kj);

#endif
