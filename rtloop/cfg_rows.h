/*
 * cfg_rows.h - row builders for schema tables (rtloop/cfg.h): each row's key
 * is the stringified field name, so a key can never point at another field.
 * A table defines ROW_SECTION (the INI section) and ROW_STRUCT (the target
 * struct type) before using them.
 */
#ifndef RTRIG_RTLOOP_CFG_ROWS_H
#define RTRIG_RTLOOP_CFG_ROWS_H

#include <stddef.h>

#include "rtloop/cfg.h"

#define ROW_D(field, def_, unit_, lo, hi, doc_)                                                  \
	{ .section = ROW_SECTION, .key = #field, .type = CFG_DOUBLE,                             \
	  .offset = offsetof(ROW_STRUCT, field), .min = (lo), .max = (hi), .def = (def_),        \
	  .unit = (unit_), .doc = (doc_) }
#define ROW_I(field, def_, unit_, lo, hi, doc_)                                                  \
	{ .section = ROW_SECTION, .key = #field, .type = CFG_INT,                                \
	  .offset = offsetof(ROW_STRUCT, field), .min = (lo), .max = (hi), .def = (def_),        \
	  .unit = (unit_), .doc = (doc_) }
#define ROW_B(field, def_, doc_)                                                                 \
	{ .section = ROW_SECTION, .key = #field, .type = CFG_BOOL,                               \
	  .offset = offsetof(ROW_STRUCT, field), .def = (def_), .unit = "", .doc = (doc_) }
#define ROW_E(field, def_, choices_, doc_)                                                       \
	{ .section = ROW_SECTION, .key = #field, .type = CFG_ENUM,                               \
	  .offset = offsetof(ROW_STRUCT, field), .def = (def_), .unit = "",                      \
	  .choices = (choices_), .doc = (doc_) }
/* A string key; min_len 0 allows the empty string. */
#define ROW_S(field, def_, min_len, doc_)                                                        \
	{ .section = ROW_SECTION, .key = #field, .type = CFG_STRING,                             \
	  .offset = offsetof(ROW_STRUCT, field), .min = (min_len), .def = (def_), .unit = "",    \
	  .str_size = sizeof(((ROW_STRUCT *)0)->field), .doc = (doc_) }

#define ROW_SCHEMA(table, target_)                                                               \
	((struct cfg_schema){ .keys = (table), .nkeys = sizeof(table) / sizeof((table)[0]),      \
			      .target = (target_) })

#endif
