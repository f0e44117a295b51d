/*
 * test_cli_abuse.c - rigsim, the daemons (rtloop, xbeed, stepperd,
 * servod, loadcelld) and canhub given bad command lines and bad files (issue 9, "Bad
 * input"), and the checks themselves shown to catch a broken program. The
 * other programs are test_cli_abuse_rtctl.c (every rtctl verb) and
 * test_cli_abuse_tune_fit.c (rigtune, rigfit); all three judge every
 * invocation by the rules below, through cli_check() (cli_abuse.h).
 *
 * The bad input: no arguments; "" in every position; oversized arguments;
 * binary bytes, invalid UTF-8 and escape sequences; option values missing
 * at the end; unknown and repeated options (more --set than any program
 * keeps); missing files, directories, /dev/null, an unreadable
 * file (the child drops to nobody when the test runs as root) and a FIFO
 * given as files; numbers out of range or with junk (rtloop's
 * --latency-test options, rigsim --offline's); output paths in missing
 * directories.
 *
 * Every invocation must: end normally (not by a signal, not hang: killed
 * after 10 s and failed), with the exit status of the project's
 * convention (2 usage or configuration, 1 runtime failure, e.g. an output
 * that cannot be created or rtloop's socket unreachable); write an error
 * on stderr whose first line starts with the program's name; keep stderr
 * and stdout bounded (an oversized argument is never echoed whole) and
 * printable (no control bytes but newline and tab, valid UTF-8: no raw
 * escape sequence reaches the terminal); carry no sanitizer report (SAN=1
 * builds); leave no process behind in its process group and no shared
 * memory object of the private instance (or a new one of the default
 * instance "rtrig") in /dev/shm.
 *
 * Oversized: Linux caps one argv string at MAX_ARG_STRLEN (128 KiB with
 * its NUL), so arguments are BIG_ARG bytes, the largest execve takes
 * (1 MiB goes into files instead: a 1 MiB line, 1 MiB of random bytes).
 * argv cannot hold NUL bytes; the files do.
 *
 * Under SAN=1 LeakSanitizer runs on every 8th invocation (its exit scan
 * costs more than the rest of a start-up); ASAN_OPTIONS in the
 * environment overrides that.
 *
 * Programs run with argv[0] set to their name, in a private directory of
 * their own (outputs with default names land there), stdin /dev/null.
 * Failures are collected per test (each says the line of its case, the
 * command abbreviated and what was wrong) so one run shows them all.
 */
#include <stdio.h>
#include <string.h>

#include "tests/cli/cli_abuse.h"

/* ---- the daemons and rigsim: rt_cli and their own options ---- */

static void common_config_cases(int p)
{
	/* -c and its value in every bad form */
	T(W_USAGE, 0, p, "-c");
	T(W_USAGE, 0, p, "-c", "");
	T(W_USAGE, 0, p, "-c", cx.f_missing);
	T(W_USAGE, 0, p, "-c", cx.f_dir);
	T(W_USAGE, 0, p, "-c", cx.f_null);
	T(W_USAGE, 0, p, "-c", cx.f_fifo);
	T(W_USAGE, F_NOBODY, p, "-c", cx.f_unread);
	T(W_USAGE, 0, p, "-c", cx.f_bigline);
	T(W_USAGE, 0, p, "-c", cx.f_random);
	T(W_USAGE, 0, p, "-c", cx.big);
	T(W_USAGE, 0, p, "-c", cx.big_path);
	T(W_USAGE, 0, p, "-c", cx.bytes);
	T(W_USAGE, 0, p, "-c", cx.esc);
	T(W_USAGE, 0, p, "-c", cx.bad_utf8);
	T(W_USAGE, 0, p, "--config=");
	T(W_USAGE, 0, p, "-c", cx.f_min, "-c", cx.f_min);
	/* options */
	T(W_USAGE, 0, p, "");
	T(W_USAGE, 0, p, "--bogus");
	T(W_USAGE, 0, p, "--bogus=1");
	T(W_USAGE, 0, p, "-x");
	T(W_USAGE, 0, p, "--help=yes");
	T(W_USAGE, 0, p, "--dump-config=yes");
	T(W_USAGE, 0, p, cx.big);
	T(W_USAGE, 0, p, cx.big_dash);
	T(W_USAGE, 0, p, cx.bytes);
	T(W_USAGE, 0, p, cx.esc);
	T(W_USAGE, 0, p, cx.bad_utf8);
	T(W_USAGE, 0, p, "-c", cx.f_min, "stray");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--", cx.big);
	/* --set */
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "=");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "bus.instance=");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", cx.big);
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", cx.big_set);
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", cx.big_kv);
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", cx.bytes);
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", cx.esc);
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "bus.instance=\x1b[31m");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "control.wob_setpoint_n=1e999");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "control.wob_setpoint_n=50x");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "control.wob_setpoint_n=-1");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "control.wob_setpoint_n=nan");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--set", "no_section=1");
	T(W_USAGE, 0, p, "--dump-config", "--set", "x");
	T(W_USAGE, 0, p, "--dump-config", "-c", cx.f_fifo);
}

/* 257 --set options: one more than any program keeps */
static void too_many_sets(int p)
{
	static const char *many[2 * 300 + 4];
	size_t n = 0;
	many[n++] = "-c";
	many[n++] = cx.f_min;
	for (int i = 0; i < 300; i++) {
		many[n++] = "--set";
		many[n++] = cx.set_inst;
	}
	many[n] = NULL;
	cli_check(__LINE__, W_USAGE, 0, p, many);
}

static void test_daemons(void **state)
{
	(void)state;
	int f0 = cx.failures, i0 = cx.invocations;
	const int progs[] = { RIGSIM, RTLOOP, XBEED, STEPPERD, SERVOD, LOADCELLD };
	for (size_t i = 0; i < sizeof progs / sizeof progs[0]; i++) {
		int p = progs[i];
		T0(W_USAGE, 0, p); /* no -c: none of them starts on the defaults */
		if (p == SERVOD || p == LOADCELLD) {
			/* xbeed's start (offline_daemon_start): a sample of it */
			T(W_USAGE, 0, p, "");
			T(W_USAGE, 0, p, "-c");
			T(W_USAGE, 0, p, "-c", cx.f_fifo);
			T(W_USAGE, 0, p, "-c", cx.f_random);
			T(W_USAGE, 0, p, "-c", cx.big);
			T(W_USAGE, 0, p, cx.big_dash);
			T(W_USAGE, 0, p, cx.bytes);
			T(W_USAGE, 0, p, "-c", cx.f_min, "-c", cx.f_min);
			T(W_USAGE, 0, p, "-c", cx.f_min, "--set", cx.big_set);
			T(W_USAGE, 0, p, "-c", cx.f_min, "--set", cx.esc);
			continue;
		}
		common_config_cases(p);
		too_many_sets(p);
	}
	cli_verdict("daemons and rigsim", f0, i0);
}

static void test_rtloop(void **state)
{
	(void)state;
	int f0 = cx.failures, i0 = cx.invocations;
	const int p = RTLOOP;
	/* --period-us: junk, out of range, overflow, missing, repeated, misplaced */
	const char *bad_period[] = { "", "x", "5", "100001", "1e3", "100x", "-100",
				     "99999999999999999999", " 100", cx.bytes };
	for (size_t i = 0; i < sizeof bad_period / sizeof bad_period[0]; i++)
		T(W_USAGE, 0, p, "--latency-test", "--period-us", bad_period[i]);
	T(W_USAGE, 0, p, "--latency-test", "--period-us", cx.big);
	T(W_USAGE, 0, p, "--latency-test", "--period-us");
	T(W_USAGE, 0, p, "--latency-test", "--period-us", "1000", "--period-us", "1000");
	T(W_USAGE, 0, p, "-c", cx.f_min, "--period-us", "1000");
	const char *bad_dur[] = { "", "0", "-1", "nan", "inf", "1e999", "86401", "1s", cx.bytes };
	for (size_t i = 0; i < sizeof bad_dur / sizeof bad_dur[0]; i++)
		T(W_USAGE, 0, p, "--latency-test", "--duration", bad_dur[i]);
	T(W_USAGE, 0, p, "--latency-test", "--duration", cx.big);
	T(W_USAGE, 0, p, "--latency-test", "--duration");
	T(W_USAGE, 0, p, "--latency-test", "--duration", "1", "--duration", "1");
	T(W_USAGE, 0, p, "--latency-test", "--priority", "x");
	T(W_USAGE, 0, p, "--latency-test", "--priority", "100");
	T(W_USAGE, 0, p, "--latency-test", "--priority", cx.big);
	T(W_USAGE, 0, p, "--latency-test", "--cpu", "-2");
	T(W_USAGE, 0, p, "--latency-test", "--cpu", cx.big);
	T(W_USAGE, 0, p, "--latency-test", "--cpu", cx.bytes);
	T(W_USAGE, 0, p, "--latency-test", "--cpu");
	/* repeated --cpu/--priority used to overrun the --set array */
	static const char *many[2 * 300 + 2];
	size_t n = 0;
	many[n++] = "--latency-test";
	for (int i = 0; i < 300; i++) {
		many[n++] = i % 2 ? "--cpu" : "--priority";
		many[n++] = "1";
	}
	many[n] = NULL;
	cli_check(__LINE__, W_USAGE, 0, p, many);
	/* --inputs: every kind of bad file */
	const char *bad_in[] = { "", cx.f_missing, cx.f_dir, cx.f_null, cx.f_fifo, cx.big, cx.bytes };
	for (size_t i = 0; i < sizeof bad_in / sizeof bad_in[0]; i++)
		T(W_USAGE, 0, p, "--latency-test", "--duration", "0.1", "--inputs", bad_in[i]);
	T(W_USAGE, F_NOBODY, p, "--latency-test", "--duration", "0.1", "--inputs", cx.f_unread);
	/* regular files that are no recording: refused before the test runs,
	 * as input errors */
	T(W_USAGE, 0, p, "--latency-test", "--duration", "0.1", "--inputs", cx.f_random);
	T(W_USAGE, 0, p, "--latency-test", "--duration", "0.1", "--inputs", cx.f_bigline);
	T(W_USAGE, 0, p, "--latency-test", "--duration", "0.1", "--inputs", cx.f_hdr);
	T(W_USAGE, 0, p, "--latency-test", "--inputs");
	T(W_USAGE, 0, p, "--latency-test", "-c", cx.f_fifo);
	cli_verdict("rtloop", f0, i0);
}

static void test_rigsim(void **state)
{
	(void)state;
	int f0 = cx.failures, i0 = cx.invocations;
	const int p = RIGSIM;
	T(W_USAGE, 0, p, "--offline");
	T(W_USAGE, 0, p, "--offline", "--scenario");
	const char *bad_scn[] = { "", cx.f_missing, cx.f_dir, cx.f_null, cx.f_fifo, cx.f_random, cx.f_bigline, cx.f_hdr,
				  cx.big, cx.big_path, cx.bytes, cx.esc };
	for (size_t i = 0; i < sizeof bad_scn / sizeof bad_scn[0]; i++)
		T(W_USAGE, 0, p, "--offline", "--scenario", bad_scn[i]);
	T(W_USAGE, F_NOBODY, p, "--offline", "--scenario", cx.f_unread);
	T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "--scenario", cx.f_scn);
	T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "-c", cx.f_fifo);
	const char *bad_dec[] = { "", "0", "-1", "x", "1000001", "99999999999999999999", "1.5" };
	for (size_t i = 0; i < sizeof bad_dec / sizeof bad_dec[0]; i++)
		T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "--decimate", bad_dec[i]);
	T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "--decimate", cx.big);
	T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "--decimate");
	T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "--out");
	T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "--out", "");
	T(W_USAGE, 0, p, "--offline", "--scenario", cx.f_scn, "--out", "a.csv", "--out", "b.csv");
	/* outputs that cannot be created: a runtime failure, said before the run */
	T(W_FAIL, 0, p, "--offline", "--scenario", cx.f_scn, "--out", cx.f_nodir);
	T(W_FAIL, 0, p, "--offline", "--scenario", cx.f_scn, "--out", cx.f_nodir_esc);
	T(W_FAIL, 0, p, "--offline", "--scenario", cx.f_scn, "--out", cx.f_dir);
	T(W_FAIL, 0, p, "--offline", "--scenario", cx.f_scn, "--plateaus", cx.f_nodir);
	T(W_FAIL, 0, p, "--offline", "--scenario", cx.f_scn, "--out", cx.big_path);
	/* offline options without --offline */
	T(W_USAGE, 0, p, "-c", cx.f_min, "--scenario", cx.f_scn);
	T(W_USAGE, 0, p, "-c", cx.f_min, "--json");
	cli_verdict("rigsim", f0, i0);
}

/* canhub takes one socket path; a valid one serves until SIGTERM (that
 * run is test_canhub_proc's), so only the refusals are here. */
static void test_canhub(void **state)
{
	(void)state;
	int f0 = cx.failures, i0 = cx.invocations;
	const int p = CANHUB;
	T0(W_USAGE, 0, p);
	T(W_VALID, 0, p, "--help");
	const char *bad[] = { "", "--bogus", "--help=yes", "-x", cx.big, cx.big_dash, cx.big_path,
			      cx.bytes, cx.esc, cx.bad_utf8 };
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
		T(W_USAGE, 0, p, bad[i]);
	T(W_USAGE, 0, p, "a.sock", "b.sock");
	T(W_USAGE, 0, p, "--help", "x");
	/* paths it cannot listen on: a runtime failure */
	T(W_FAIL, 0, p, cx.f_nodir);
	T(W_FAIL, 0, p, cx.f_dir);
	T(W_FAIL, 0, p, cx.f_fifo);
	T(W_FAIL, 0, p, cx.f_null);
	cli_verdict("canhub", f0, i0);
}

/* The checks themselves can fail: a program that exits 0, says nothing,
 * echoes, prints an escape sequence or hangs is caught (run through sh,
 * which stands in for a broken program). */
static void test_checks_can_fail(void **state)
{
	(void)state;
	/* borrow slot RIGFIT for /bin/sh, named "rigfit" so the prefix check passes */
	char saved[PATH_MAX];
	strcpy(saved, cx.bin[RIGFIT]);
	strcpy(cx.bin[RIGFIT], "/bin/sh");
	int f0 = cx.failures;
	cli_check(__LINE__, W_USAGE, 0, RIGFIT, (const char *const[]){ "-c", "exit 0", NULL });
	cli_check(__LINE__, W_USAGE, 0, RIGFIT, (const char *const[]){ "-c", "exit 2", NULL });
	cli_check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo \"rigfit: $1\" >&2; exit 2", "x", cx.big, NULL });
	cli_check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "printf 'rigfit: \\033[31m\\n' >&2; exit 2", NULL });
	cli_check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo 'sh: x' >&2; exit 2", NULL });
	cli_check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo 'rigfit: x' >&2; kill -SEGV $$", NULL });
	cli_check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo 'rigfit: x' >&2; sleep 30 & exit 2", NULL });
	int caught = cx.failures - f0;
	cx.failures = f0;
	strcpy(cx.bin[RIGFIT], saved);
	print_message("(the %d failures above are expected: the checks catch broken programs)\n",
		      caught);
	assert_int_equal(caught, 7);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_checks_can_fail), cmocka_unit_test(test_daemons),
		cmocka_unit_test(test_rtloop),		cmocka_unit_test(test_rigsim),
		cmocka_unit_test(test_canhub),
	};
	int rc = cmocka_run_group_tests(tests, cli_setup, cli_teardown);
	print_message("test_cli_abuse: %d invocations in all\n", cx.invocations);
	return rc;
}
