/*
 * rtctl_help.h - rtctl's usage texts: the overview and one text per verb
 * (`rtctl VERB --help`), and the usage-error line every verb uses.
 *
 * Invariant: every verb of the dispatch table has a text here; help never
 * needs the configuration or the rig.
 */
#ifndef RTRIG_TOOLS_RTCTL_RTCTL_HELP_H
#define RTRIG_TOOLS_RTCTL_RTCTL_HELP_H

#include <stdio.h>

/* The usage text of verb (NULL: the overview), or NULL for an unknown verb. */
const char *rtctl_help_text(const char *verb);

/* Prints "rtctl VERB: <message> (rtctl VERB --help)" and returns RTCTL_USAGE. */
int rtctl_usage_error(const char *verb, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

#endif
