/*
 * cli_abuse.h - the harness of test_cli_abuse, test_cli_abuse_rtctl and
 * test_cli_abuse_tune_fit (see test_cli_abuse.c for what every invocation
 * must do): the programs, the fixtures (oversized, binary
 * and escape-laden arguments; missing, unreadable, special and huge files),
 * and cli_check(), which runs one invocation and judges it, through the
 * T() and T0() macros the cases use.
 *
 * Invariant: a failed check is counted and described (line of its case,
 * command abbreviated, what was wrong), never fatal, so one run shows every
 * failure; cli_verdict() turns a test's count into its result.
 */
#ifndef RTRIG_TESTS_CLI_CLI_ABUSE_H
#define RTRIG_TESTS_CLI_CLI_ABUSE_H

#include <limits.h>
#include <stdbool.h>

#include "tests/testutil.h"

#define TIMEOUT_MS 10000
#define ERR_MAX 4096      /* stderr bound: errors, never an echo of BIG_ARG */
#define OUT_MAX 65536     /* stdout bound */
#define BIG_ARG 131000    /* < MAX_ARG_STRLEN (131072 with the NUL) */
#define BIG_FILE (1 << 20)

/* what an invocation must exit with */
enum want {
	W_USAGE = 2, /* bad usage or configuration */
	W_FAIL = 1,  /* a runtime failure (an output that cannot be made, no rtloop) */
	W_ERROR,     /* 1 or 2: either is right (said where used) */
	W_VALID,     /* valid input: 0 or 1, stderr may be empty */
};
enum { F_NOBODY = 1 }; /* run as nobody (an unreadable file means something) */

enum { RIGSIM, RTLOOP, XBEED, STEPPERD, SERVOD, LOADCELLD, RTCTL, RIGTUNE, RIGFIT, CANHUB, NPROGS };
extern const char *const cli_names[NPROGS]; /* argv[0] and the stderr prefix */
extern const char *const cli_paths[NPROGS]; /* as the build gives them */

/* The fixtures, made by cli_setup() in a private directory. */
struct cli_fx {
	char dir[256];              /* the test's private directory (the programs' cwd) */
	char bin[NPROGS][PATH_MAX]; /* absolute program paths */
	const char *inst;           /* the private bus instance */
	char set_inst[64];          /* "bus.instance=<inst>" */
	char nosock[PATH_MAX];      /* rtctl's socket: nothing listens there */
	char *big;                  /* BIG_ARG x 'A' */
	char *big_dash;             /* "--" + BIG_ARG - 2 x 'A' */
	char *big_set;              /* "bus.instance=" + 'A'... */
	char *big_kv;               /* "control.wob_setpoint_n=" + '1'... */
	char *big_path;             /* "/tmp/AAAA...": a path too long */
	char bytes[256];            /* 0x01..0xff */
	const char *esc;            /* terminal escape sequences */
	const char *bad_utf8;       /* invalid UTF-8 of every kind */
	/* files: missing, a directory, a FIFO, unreadable (mode 0), one 1 MiB
	 * line, 1 MiB of random bytes, a minimal valid configuration, a valid
	 * scenario, a CSV header without rows, a valid plateau table, outputs
	 * in a missing directory (plain and with escapes), /dev/null */
	char f_missing[PATH_MAX], f_dir[PATH_MAX], f_fifo[PATH_MAX], f_unread[PATH_MAX];
	char f_bigline[PATH_MAX], f_random[PATH_MAX], f_min[PATH_MAX], f_scn[PATH_MAX];
	char f_hdr[PATH_MAX], f_plateaus[PATH_MAX], f_nodir[PATH_MAX], f_nodir_esc[PATH_MAX];
	const char *f_null;
	int failures, invocations; /* so far, over every test */
};
extern struct cli_fx cx;

/* Runs prog with args (NULL-terminated) as flags say and judges it; a
 * failure is printed and counted in cx.failures. */
void cli_check(int line, enum want want, unsigned flags, int prog, const char *const *args);
#define T(want, flags, prog, ...)                                                                \
	cli_check(__LINE__, want, flags, prog, (const char *const[]){ __VA_ARGS__, NULL })
#define T0(want, flags, prog) cli_check(__LINE__, want, flags, prog, (const char *const[]){ NULL })

/* The group setup and teardown (cmocka's signature). */
int cli_setup(void **state);
int cli_teardown(void **state);

/* Prints the invocations of "what" since before_inv and fails the test on any
 * failure since before_failures. */
void cli_verdict(const char *what, int before_failures, int before_inv);

#endif
