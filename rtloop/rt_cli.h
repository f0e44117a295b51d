/*
 * rt_cli.h - the command line every rig daemon shares: -c FILE, --set
 * section.key=value (repeatable), --dump-config, -h/--help; FILE required
 * unless only dumping. Programs with more options (rtloop, rigsim) parse
 * their own.
 */
#ifndef RTRIG_RTLOOP_RT_CLI_H
#define RTRIG_RTLOOP_RT_CLI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#define RT_CLI_MAX_SETS 256

struct rt_cli {
	const char *config;              /* -c FILE (NULL with --dump-config alone) */
	const char *sets[RT_CLI_MAX_SETS]; /* the --set arguments, in order */
	size_t nsets;
	bool dump;                       /* --dump-config */
};

/* Parses argv; usage(f) prints the program's help. Returns -1 to go on, or
 * the exit status to leave with: 0 after --help, 2 on a usage error (said
 * on stderr as "prog: ..."). */
int rt_cli_parse(int argc, char **argv, const char *prog, void (*usage)(FILE *f),
		 struct rt_cli *o);

#endif
