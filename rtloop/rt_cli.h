/*
 * rt_cli.h - the command line every rig daemon shares: -c FILE, --set
 * section.key=value (repeatable), --dump-config, -h/--help; FILE required
 * unless only dumping. Programs with more options (rtloop, rigsim) parse
 * their own, with the helpers below, which every program's argument
 * handling uses (rtctl, rigtune, rigfit too).
 *
 * Invariants of every message these helpers write, and of every program's
 * argument errors:
 *  - one line on stderr starting "prog: ", exit status 2 (usage);
 *  - what the user typed is quoted through rt_cli_quote(): at most
 *    RT_CLI_QUOTE_MAX bytes of it (an oversized argument is never echoed
 *    whole), control bytes, escape sequences and invalid UTF-8 as \xHH
 *    (nothing reaches the terminal but printable text);
 *  - an option that takes one value given twice is refused (not last-wins).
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
 * on stderr as "prog: ..."). -c FILE is checked by rt_cli_input(). */
int rt_cli_parse(int argc, char **argv, const char *prog, void (*usage)(FILE *f),
		 struct rt_cli *o);

/* Bytes of an argument a message shows at most, and the buffer that holds
 * the quoted form (every byte may become \xHH, plus the length note). */
#define RT_CLI_QUOTE_MAX 64
#define RT_CLI_QUOTE_SIZE (4 * RT_CLI_QUOTE_MAX + 48)

/* s made safe to quote in a message (see the invariants above), in buf;
 * a longer s ends "... (N bytes)". Returns buf. */
const char *rt_cli_quote(char buf[RT_CLI_QUOTE_SIZE], const char *s);

/* The same for a whole message of up to max bytes (longer: cut, with the
 * note), into dst of n bytes (n >= 4 * max + 48). Returns dst. */
const char *rt_cli_escape(char *dst, size_t n, const char *s, size_t max);

/* Prints "prog: msg\n" with msg escaped as above (at most 1024 bytes of
 * it): for messages that carry a path or a value, such as a loader's. */
void rt_cli_print(const char *prog, const char *msg);

/* Prints "prog: " and the formatted message, escaped and cut as by
 * rt_cli_print(). */
void rt_cli_printf(const char *prog, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* An input file named on the command line (what: the option, e.g. "-c",
 * or "the scenario"): 0 when it opens for reading and is a regular file;
 * else -1 after "prog: PATH: reason (WHAT: fix)" on stderr (the loaders'
 * "PATH: cannot open: ..." form). Refuses ""
 * (an empty name), a missing or unreadable file, a directory, a FIFO or
 * pipe (reading it would wait for a writer) and a device. */
int rt_cli_input(const char *prog, const char *what, const char *path);

/* An output file named on the command line, checked before any work is
 * done (nothing is created): 0 when it can be created or overwritten;
 * else -1 after "prog: WHAT "PATH": reason" on stderr: an empty name, a
 * directory, a directory that does not exist or cannot be written. */
int rt_cli_output(const char *prog, const char *what, const char *path);

/* The error getopt_long() returned ('?' or ':', with an optstring that
 * starts with ':' and opterr = 0) said as "prog: ..." with the option
 * quoted, and a pointer to `prog --help`. Returns 2. */
int rt_cli_getopt_error(const char *prog, int c, char **argv);

/* A single-valued option: stores val in *slot, or refuses a second one
 * ("prog: OPT given twice ..."). 0, or -1 after the message. */
int rt_cli_once(const char *prog, const char *opt, const char **slot, const char *val);

#endif
