/*
 * test_cli_abuse_rtctl.c - rtctl given bad command lines and bad files
 * (issue 9, "Bad input"): its global options (-c in every bad form,
 * --instance, --socket) and the verb's position; every verb with nothing,
 * "", an oversized argument, binary bytes, escape sequences and unknown
 * options; record's --duration, --priority, --channels and its output file
 * (in a missing directory, a directory, a path too long); set's and mode's
 * KEY=VALUE forms; status --watch and --count; sweep's files and timeout;
 * run's scenario in every bad form and its options.
 *
 * No rtloop runs: rtctl's socket is a path where nothing listens, so a
 * well-formed request fails there (exit 1) and a malformed one is refused
 * before (exit 2). Every invocation is judged by the rules in
 * test_cli_abuse.c (cli_check(), cli_abuse.h): the convention's exit
 * status, an error on stderr starting with "rtctl", bounded printable
 * output, no sanitizer report, nothing left behind.
 */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "tests/cli/cli_abuse.h"

#define G "--instance", cx.inst, "--socket", cx.nosock

static void test_rtctl(void **state)
{
	(void)state;
	int f0 = cx.failures, i0 = cx.invocations;
	const int p = RTCTL;
	/* global options and the verb's position */
	T0(W_USAGE, 0, p);
	T(W_USAGE, 0, p, "");
	T(W_USAGE, 0, p, cx.big);
	T(W_USAGE, 0, p, cx.bytes);
	T(W_USAGE, 0, p, cx.esc);
	T(W_USAGE, 0, p, cx.bad_utf8);
	T(W_USAGE, 0, p, "--bogus", "status");
	T(W_USAGE, 0, p, cx.big_dash, "status");
	T(W_USAGE, 0, p, "-c");
	T(W_USAGE, 0, p, "--instance");
	T(W_USAGE, 0, p, "--socket");
	T(W_USAGE, 0, p, G);
	const char *bad_cfg[] = { "", cx.f_missing, cx.f_dir, cx.f_null, cx.f_fifo, cx.f_random, cx.f_bigline, cx.big,
				  cx.big_path, cx.bytes };
	for (size_t i = 0; i < sizeof bad_cfg / sizeof bad_cfg[0]; i++)
		T(W_USAGE, 0, p, "-c", bad_cfg[i], G, "status");
	T(W_USAGE, F_NOBODY, p, "-c", cx.f_unread, G, "status");
	T(W_USAGE, 0, p, "-c", cx.f_min, "-c", cx.f_min, G, "status");
	T(W_USAGE, 0, p, "--instance", "", "--socket", cx.nosock, "status");
	T(W_USAGE, 0, p, "--instance", cx.big, "--socket", cx.nosock, "status");
	T(W_USAGE, 0, p, "--instance", cx.bytes, "--socket", cx.nosock, "status");
	T(W_USAGE, 0, p, "--instance", "a", G, "status");
	T(W_USAGE, 0, p, "--instance", cx.inst, "--socket", cx.big, "estop");
	T(W_FAIL, 0, p, "--instance", cx.inst, "--socket", "", "estop");
	T(W_FAIL, 0, p, "--instance", cx.inst, "--socket", cx.f_dir, "estop");
	T(W_FAIL, 0, p, "--instance", cx.inst, "--socket", cx.f_min, "estop");

	/* every verb: nothing, "", oversized, binary, an unknown option */
	static const char *const verbs[] = { "status", "mode",	  "set",    "get",   "estop", "reset",
					     "tare",   "latency", "record", "sweep", "run" };
	/* without arguments: the verbs that need some refuse (2); the others
	 * are valid and find no rtloop (1; status: the rig is not alive) */
	static const enum want bare[] = { W_VALID, W_USAGE, W_USAGE, W_FAIL,  W_FAIL, W_FAIL,
					  W_FAIL,  W_FAIL,  W_USAGE, W_FAIL, W_USAGE };
	for (size_t v = 0; v < sizeof verbs / sizeof verbs[0]; v++) {
		const char *vb = verbs[v];
		T(bare[v], 0, p, G, vb);
		/* get "" and get big: refused here; get with a key goes to rtloop;
		 * record's argument is the file to write (below) */
		const bool rec = !strcmp(vb, "record");
		T(W_USAGE, 0, p, G, vb, "");
		T(rec ? W_FAIL : W_USAGE, 0, p, G, vb, cx.big);
		if (!rec)
			T(!strcmp(vb, "get") ? W_FAIL : W_USAGE, 0, p, G, vb, cx.esc);
		T(rec ? W_FAIL : W_USAGE, 0, p, G, vb, cx.bytes); /* holds '/': no such directory */
		T(!strcmp(vb, "get") ? W_FAIL : W_USAGE, 0, p, G, vb, "--bogus");
		T(W_USAGE, 0, p, G, vb, cx.big_dash);
	}

	/* record */
	const char *rec = "rec.csv";
	T(W_USAGE, 0, p, G, "record", rec, "--duration");
	const char *bad_secs[] = { "", "0", "-1", "nan", "inf", "1e999", "1e300", "x", "1s", cx.bytes };
	for (size_t i = 0; i < sizeof bad_secs / sizeof bad_secs[0]; i++)
		T(W_USAGE, 0, p, G, "record", rec, "--duration", bad_secs[i]);
	T(W_USAGE, 0, p, G, "record", rec, "--duration", cx.big);
	T(W_USAGE, 0, p, G, "record", rec, "--duration", "1", "--duration", "1");
	T(W_USAGE, 0, p, G, "record", rec, "--priority");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "0");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "100");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "1x");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", cx.big);
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "1", "--priority", "1");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", "xbee", "--channels", "ctl");
	/* an odd but valid file name: recorded (no channel here) and named in
	 * the summary quoted */
	T(W_VALID, 0, p, G, "record", cx.esc, "--duration", "0.2");
	T(W_USAGE, 0, p, G, "record", rec, "--channels");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", "");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", ",");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", "xbee,bogus");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", cx.big);
	T(W_USAGE, 0, p, G, "record", rec, "--channels", cx.bytes);
	T(W_USAGE, 0, p, G, "record", rec, "--channels", cx.esc);
	T(W_USAGE, 0, p, G, "record", rec, rec);
	/* the output file: "" (usage), a missing directory, a directory, a
	 * path too long (runtime failures, said before recording anything) */
	T(W_USAGE, 0, p, G, "record", "");
	T(W_FAIL, 0, p, G, "record", cx.f_nodir, "--duration", "1");
	T(W_FAIL, 0, p, G, "record", cx.f_nodir_esc, "--duration", "1");
	T(W_FAIL, 0, p, G, "record", cx.f_dir, "--duration", "1");
	T(W_FAIL, 0, p, G, "record", cx.big_path, "--duration", "1");

	/* set and mode: KEY=VALUE forms (shape checked here, values by rtloop) */
	const char *bad_kv[] = { "", "=", "=1", "a=", "a", "a =1", "a= 1", "a=1\tb=2", "a=1\nget",
				 cx.big };
	for (size_t i = 0; i < sizeof bad_kv / sizeof bad_kv[0]; i++) {
		T(W_USAGE, 0, p, G, "set", bad_kv[i]);
		T(W_USAGE, 0, p, G, "mode", "wob", bad_kv[i]);
	}
	T(W_USAGE, 0, p, G, "set", cx.big_kv);
	T(W_USAGE, 0, p, G, "set", "a=1", "b=2", "c=3", "d=4", "e=5", "f=6", "g=7", "h=8", "i=9");
	T(W_FAIL, 0, p, G, "set", "wob_n=1e999"); /* well formed: rtloop judges it (unreachable) */
	T(W_FAIL, 0, p, G, "set", "wob_n=\x1b[31m");
	T(W_USAGE, 0, p, G, "mode", "WOB");
	T(W_USAGE, 0, p, G, "mode", "idle", "idle");
	T(W_USAGE, 0, p, G, "get", "a", "b");
	T(W_USAGE, 0, p, G, "get", "a b");
	T(W_USAGE, 0, p, G, "estop", "now");
	T(W_USAGE, 0, p, G, "latency", "bins");

	/* status */
	T(W_USAGE, 0, p, G, "status", "--count");
	const char *bad_count[] = { "", "0", "-1", "x", "1.5", "99999999999999999999", cx.big };
	for (size_t i = 0; i < sizeof bad_count / sizeof bad_count[0]; i++)
		T(W_USAGE, 0, p, G, "status", "--watch", "--count", bad_count[i]);
	T(W_USAGE, 0, p, G, "status", "--watch", "x");
	T(W_USAGE, 0, p, G, "status", "--watch", "1e9");
	T(W_USAGE, 0, p, G, "status", "--watch", "--watch");
	T(W_USAGE, 0, p, G, "status", "--count", "2");
	T(W_USAGE, 0, p, G, "status", "--watch", "--count", "1", "--count", "1");
	T(W_USAGE, 0, p, G, "status", "--json", "x");

	/* sweep: the files are judged before rtloop is asked */
	T(W_USAGE, 0, p, G, "sweep", "--out");
	T(W_USAGE, 0, p, G, "sweep", "--record");
	T(W_USAGE, 0, p, G, "sweep", "--timeout");
	T(W_USAGE, 0, p, G, "sweep", "--out", "");
	T(W_USAGE, 0, p, G, "sweep", "--record", "");
	T(W_USAGE, 0, p, G, "sweep", "--out", "a.csv", "--out", "b.csv");
	for (size_t i = 0; i < sizeof bad_secs / sizeof bad_secs[0]; i++)
		T(W_USAGE, 0, p, G, "sweep", "--timeout", bad_secs[i]);
	T(W_USAGE, 0, p, G, "sweep", "--timeout", cx.big);
	T(W_FAIL, 0, p, G, "sweep", "--out", cx.f_nodir);
	T(W_FAIL, 0, p, G, "sweep", "--out", cx.f_dir);
	T(W_FAIL, 0, p, G, "sweep", "--record", cx.f_nodir_esc);
	T(W_FAIL, 0, p, G, "sweep", "--out", cx.big_path);

	/* run: the scenario in every bad form, then its options */
	const char *bad_scn[] = { cx.f_missing, cx.f_dir, cx.f_null, cx.f_fifo, cx.f_random, cx.f_bigline, cx.f_hdr,
				  cx.big_path, cx.esc };
	for (size_t i = 0; i < sizeof bad_scn / sizeof bad_scn[0]; i++)
		T(W_USAGE, 0, p, G, "run", bad_scn[i]);
	T(W_USAGE, F_NOBODY, p, G, "run", cx.f_unread);
	T(W_USAGE, 0, p, G, "run", cx.f_scn, cx.f_scn);
	T(W_USAGE, 0, p, G, "run", cx.f_scn, "--record");
	T(W_USAGE, 0, p, G, "run", cx.f_scn, "--record", "");
	T(W_USAGE, 0, p, G, "run", cx.f_scn, "--record", "a.csv", "--record", "b.csv");
	T(W_FAIL, 0, p, G, "run", cx.f_scn, "--record", cx.f_nodir);
	T(W_FAIL, 0, p, G, "run", cx.f_scn); /* valid: no rtloop to play it to */
	cli_verdict("rtctl", f0, i0);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rtctl),
	};
	int rc = cmocka_run_group_tests(tests, cli_setup, cli_teardown);
	print_message("test_cli_abuse_rtctl: %d invocations in all\n", cx.invocations);
	return rc;
}
