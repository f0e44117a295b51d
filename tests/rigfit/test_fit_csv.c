/*
 * test_fit_csv.c - rigfit's CSV reader and column mapping, and the
 * program's refusals: a missing column, a bad number, an empty file, a
 * short row, a duplicate column, a file with only comments, binary data,
 * each with "file:line: column NAME: ..."; the comments before the header
 * kept and "# KEY = VALUE" found in them; mappings with units converted
 * to SI and bad mappings refused; and through the binary, the exit status
 * (0 ok, 1 no usable data, 2 usage or input error), --help on every verb,
 * the output path judged before any work by every verb, and a plot
 * without gnuplot failing clearly while the report is printed; a column
 * that is not there, with the columns of its quantity the file has and
 * the --map options to read them (rtctl record's CHANNEL.FIELD names).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/rigfit/rf_testlib.h"
#include "tests/testutil.h"
#include "tools/rigfit/fit_map.h"

#ifndef RIGFIT_BIN
#error "RIGFIT_BIN must name the rigfit program"
#endif

static const struct fit_csv_req REQ[] = {
	{ "t_s", "t_s", 1, true, false, false },
	{ "tob_nm", "tob_nm", 1, true, false, false },
	{ "wob_n", "wob_n", 1, false, true, false },
};

/* Reading text must fail with "path:line: why..." (line 0: "path: why");
 * a missing column with FIT_CSV_NO_COLUMN and the header's names kept. */
static void expect_refusal(const char *text, int line, const char *why)
{
	const char *p = rf_write("in.csv", text);
	struct fit_csv t;
	char err[FIT_ERR_MAX];
	int rc = fit_csv_read(p, REQ, 3, &t, err);
	if (strstr(why, "no such column")) {
		assert_int_equal(rc, FIT_CSV_NO_COLUMN);
		assert_int_equal(t.missing, 1);
		assert_true(t.nnames > 0);
		assert_string_equal(t.names[0], "t_s");
	} else {
		assert_int_equal(rc, -1);
		assert_null(t.names);
	}
	assert_int_equal(t.nrows, 0);
	assert_null(t.col[0]);
	fit_csv_free(&t);
	char want[256];
	if (line)
		snprintf(want, sizeof want, "%s:%d: %s", p, line, why);
	else
		snprintf(want, sizeof want, "%s: %s", p, why);
	if (strncmp(err, want, strlen(want)))
		fail_msg("got \"%s\", want it to start with \"%s\"", err, want);
}

static void test_reader_refusals(void **state)
{
	(void)state;
	expect_refusal("# a comment\nt_s,wob_n\n0,1\n", 2, "column tob_nm: no such column");
	expect_refusal("t_s,tob_nm\n0,0.1\n0.1,x\n", 3,
		       "column tob_nm: expected a number, got \"x\"");
	expect_refusal("t_s,tob_nm\n0,0.1\n0.1,1e999\n", 3, "column tob_nm: expected a finite number");
	expect_refusal("t_s,tob_nm\n0,nan\n", 2, "column tob_nm: expected a finite number");
	expect_refusal("t_s,tob_nm\n0,\n", 2, "column tob_nm: expected a number, got \"\"");
	expect_refusal("", 0, "empty file (no header line)");
	expect_refusal("# only\n# comments\n\n", 0, "no header line (only comments)");
	expect_refusal("t_s,tob_nm\n0,0.1\n0.1\n", 3, "1 fields, the header (line 1) has 2");
	expect_refusal("t_s,tob_nm,t_s\n0,1,2\n", 1, "column t_s appears twice");
	/* a NUL byte inside line 3 */
	static const char bin[] = "t_s,tob_nm\n0,0.1\n0.1,0.\0002\n";
	const char *b = rf_tmp("bin.csv");
	FILE *f = fopen(b, "w");
	assert_non_null(f);
	assert_int_equal(fwrite(bin, 1, sizeof bin - 1, f), sizeof bin - 1);
	assert_int_equal(fclose(f), 0);
	struct fit_csv tb;
	char eb[FIT_ERR_MAX], wb[256];
	assert_int_equal(fit_csv_read(b, REQ, 3, &tb, eb), -1);
	snprintf(wb, sizeof wb, "%s:3: binary data", b);
	if (strncmp(eb, wb, strlen(wb)))
		fail_msg("got \"%s\", want \"%s...\"", eb, wb);
	const char *p = rf_tmp("absent.csv");
	struct fit_csv t;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_csv_read(p, REQ, 3, &t, err), -1);
	assert_non_null(strstr(err, "cannot open"));
	rf_cleanup();
}

static void test_reader_reads(void **state)
{
	(void)state;
	/* comments, CRLF, spaces, a text column, an empty optional field, a
	 * subnormal (rigsim writes decaying values down to 5e-324) */
	const char *p = rf_write("ok.csv", "# rigsim\r\n t_s , phase,tob_nm,wob_n\r\n"
					   "0.0,a,0.5,\r\n0.001, b ,4.94e-323,2\r\n\r\n");
	struct fit_csv t;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_csv_read(p, REQ, 3, &t, err), 0);
	assert_int_equal(t.nrows, 2);
	assert_int_equal(t.header_line, 2);
	assert_int_equal(t.line[1], 4);
	assert_true(t.col[1][0] == 0.5 && t.col[1][1] > 0 && t.col[1][1] < 1e-300);
	assert_true(isnan(t.col[2][0]) && t.col[2][1] == 2);
	fit_csv_free(&t);
	/* an optional column may be absent; a header without rows is not an error */
	p = rf_write("ok.csv", "t_s,tob_nm\n");
	assert_int_equal(fit_csv_read(p, REQ, 3, &t, err), 0);
	assert_int_equal(t.nrows, 0);
	assert_null(t.col[2]);
	fit_csv_free(&t);
	rf_cleanup();
}

/* The comments before the header are kept; "# KEY = VALUE" lines are
 * found by key (blanks trimmed, CRLF too), others and notes after the
 * header are not. */
static void test_reader_preamble(void **state)
{
	(void)state;
	const char *p = rf_write("pre.csv", "# sweep plateaus from rigsim\r\n#plant.coupling=rigid \r\n"
					    "# plant.couplings = x\r\nt_s,tob_nm\n0,1\n"
					    "# other = 3\n");
	struct fit_csv t;
	char err[FIT_ERR_MAX], v[16];
	assert_int_equal(fit_csv_read(p, REQ, 3, &t, err), 0);
	assert_string_equal(t.preamble, "# sweep plateaus from rigsim\n#plant.coupling=rigid\n"
					"# plant.couplings = x\n");
	assert_int_equal(fit_csv_preamble_value(&t, "plant.coupling", v, sizeof v), 1);
	assert_string_equal(v, "rigid");
	assert_int_equal(fit_csv_preamble_value(&t, "other", v, sizeof v), 0);
	assert_int_equal(fit_csv_preamble_value(&t, "sweep", v, sizeof v), 0);
	fit_csv_free(&t);
	/* no comments: no preamble, no value */
	p = rf_write("pre.csv", "t_s,tob_nm\n0,1\n");
	assert_int_equal(fit_csv_read(p, REQ, 3, &t, err), 0);
	assert_null(t.preamble);
	assert_int_equal(fit_csv_preamble_value(&t, "plant.coupling", v, sizeof v), 0);
	fit_csv_free(&t);
	rf_cleanup();
}

/* An rtctl recording: notes between rows, one channel per row; the rows
 * whose key (the bit speed here) is empty are other channels', skipped. */
static void test_sparse_recording(void **state)
{
	(void)state;
	static const struct fit_csv_req req[] = {
		{ "t_s", "t_s", 1, true, false, false },
		{ "omega2_rad_s", "ctl.omega2_rad_s", 1, true, false, true },
		{ "tob_nm", "ctl.tob_nm", 1, false, true, false },
	};
	const char *p = rf_write("rec.csv", "# rtctl record: ...\n"
					    "t_s,channel,xbee.omega2_rad_s,ctl.omega2_rad_s,ctl.tob_nm\n"
					    "0.000,xbee,1.5,,\n"
					    "0.001,ctl,,1.5,0.1\n"
					    "# t_s=0.001500 gap xbee: no record for 0.020 s\n"
					    "0.002,xbee,1.6,,\n"
					    "0.002,ctl,,1.6,0.2\n"
					    "# end: 0.002 s recorded\n");
	struct fit_csv t;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_csv_read(p, req, 3, &t, err), 0);
	assert_int_equal(t.nrows, 2);
	assert_int_equal(t.skipped, 2);
	assert_true(t.col[1][0] == 1.5 && t.col[1][1] == 1.6);
	assert_true(t.col[2][1] == 0.2);
	assert_int_equal(t.line[1], 7);
	fit_csv_free(&t);
}

/* A header like rtctl record's (CHANNEL.FIELD with unit suffixes). */
#define RTCTL_HEADER                                                                              \
	"# rtctl record: instance rig, config /etc/rtrig/rig.ini; t_s = seconds since "          \
	"CLOCK_MONOTONIC 5123.000000000 s\n"                                                     \
	"# channels: xbee (window 0.030 s) loadcell (window 0.003 s) ctl (window 0.003 s)\n"    \
	"t_s,channel,seq,epoch,xbee.omega2_rad_s,xbee.domega2_rad_s2,loadcell.wob_n,"              \
	"loadcell.tob_nm,ctl.cycle,ctl.omega1_rad_s,ctl.omega2_rad_s,ctl.wob_n,ctl.tob_nm,"        \
	"ctl.omega2_used_rad_s\n"

/* Reading p through m must be refused with want in the message. */
static void map_refusal(const struct fit_map *m, const char *verb, const char *p,
			const struct fit_col *cols, size_t n, const char *want)
{
	struct fit_csv t;
	char err[FIT_ERR_MAX];
	assert_int_equal(fit_map_read(m, verb, p, cols, n, &t, err), -1);
	assert_null(t.names); /* freed with the refusal */
	if (!strstr(err, want))
		fail_msg("got \"%s\", want \"%s\" in it", err, want);
}

/* A column that is not there: the columns of that quantity the file has,
 * and the --map options that read the verb's quantities from one channel. */
static void test_missing_column_hint(void **state)
{
	(void)state;
	const char *p = rf_write("rec.csv", RTCTL_HEADER
				 "0.000100,xbee,1,1,2.5,0.1,,,,,,,,\n"
				 "0.000300,loadcell,1,1,,,50,0.07,,,,,,\n"
				 "0.001200,ctl,1,1,,,,,1,10.4,2.5,50,0.07,2.5\n");
	const struct fit_col rec[] = {
		{ FQ_T, "t_s", true, false },
		{ FQ_OMEGA2, "omega2_meas_rad_s", true, false },
		{ FQ_WOB, "wob_meas_n", true, false },
		{ FQ_TOB, "tob_meas_nm", true, false },
	};
	struct fit_map m;
	struct fit_csv t;
	char err[FIT_ERR_MAX];
	fit_map_init(&m);
	map_refusal(&m, "--recording", p, rec, 4,
		    ":3: column omega2_meas_rad_s (omega2_rad_s): no such column in the header; "
		    "columns of this quantity: xbee.omega2_rad_s, ctl.omega2_rad_s; say which with "
		    "--map, e.g. --map omega2_rad_s=ctl.omega2_rad_s --map wob_n=ctl.wob_n --map "
		    "tob_nm=ctl.tob_nm (every quantity from the one channel ctl");
	/* the bit speed mapped to xbee's: WOB and TOB are not in xbee's rows,
	 * so the hint names one channel with all three (replacing the user's) */
	assert_int_equal(fit_map_parse(&m, "omega2_rad_s=xbee.omega2_rad_s", err), 0);
	map_refusal(&m, "--recording", p, rec, 4,
		    "column wob_meas_n (wob_n): no such column in the header; columns of this "
		    "quantity: loadcell.wob_n, ctl.wob_n; say which with --map, e.g. --map "
		    "omega2_rad_s=ctl.omega2_rad_s --map wob_n=ctl.wob_n --map tob_nm=ctl.tob_nm");
	/* ... and mapped across channels: an empty field, said why */
	assert_int_equal(fit_map_parse(&m, "wob_n=loadcell.wob_n", err), 0);
	assert_int_equal(fit_map_parse(&m, "tob_nm=loadcell.tob_nm", err), 0);
	map_refusal(&m, "--recording", p, rec, 4,
		    ":4: column loadcell.wob_n (wob_n): expected a number, got \"\" (rows are read "
		    "where xbee.omega2_rad_s is filled, and such a row holds only channel xbee's "
		    "fields, which have no wob_n: read every quantity from one channel that has "
		    "them all");
	/* the hint's mapping reads the file */
	fit_map_init(&m);
	assert_int_equal(fit_map_parse(&m, "omega2_rad_s=ctl.omega2_rad_s", err), 0);
	assert_int_equal(fit_map_parse(&m, "wob_n=ctl.wob_n", err), 0);
	assert_int_equal(fit_map_parse(&m, "tob_nm=ctl.tob_nm", err), 0);
	assert_int_equal(fit_map_read(&m, "--recording", p, rec, 4, &t, err), 0);
	assert_int_equal(t.nrows, 1);
	assert_int_equal(t.skipped, 2);
	assert_true(t.col[2][0] == 50);
	fit_csv_free(&t);
	/* a recording given as a plateau table */
	const struct fit_col tab[] = {
		{ FQ_WOB, "wob_n", true, false },
		{ FQ_OMEGA2, "omega2_rad_s", true, false },
	};
	fit_map_init(&m);
	map_refusal(&m, "plateau table", p, tab, 2,
		    "column wob_n: no such column in the header; a recording (it has t_s)? read it "
		    "with --recording");
	/* another lab's file: nothing named like the quantity */
	p = rf_write("lab.csv", "time_s,bit_speed,torque\n0,1,2\n");
	const struct fit_col sev[] = {
		{ FQ_T, "t_s", true, false },
		{ FQ_OMEGA2, "omega2_meas_rad_s", true, false },
	};
	assert_int_equal(fit_map_parse(&m, "t_s=time_s", err), 0);
	map_refusal(&m, "severity", p, sev, 2,
		    "no column is named like omega2_rad_s (omega2_UNIT, also after a CHANNEL. "
		    "prefix): name the bit speed's column with --map omega2_rad_s=COLUMN");
	rf_cleanup();
}

static void test_mapping(void **state)
{
	(void)state;
	struct fit_map m;
	char err[FIT_ERR_MAX];
	fit_map_init(&m);
	assert_int_equal(fit_map_parse(&m, "omega2_rpm=bit_speed_rpm", err), 0);
	assert_int_equal(fit_map_parse(&m, "t_ms=time", err), 0);
	assert_int_equal(fit_map_parse(&m, "omega2_rad_s=x", err), -1);
	assert_non_null(strstr(err, "omega2_rad_s is already mapped (as omega2_rpm=bit_speed_rpm)"));
	assert_int_equal(fit_map_parse(&m, "omega2_rmp=x", err), -1);
	assert_non_null(strstr(err, "unknown logical name \"omega2_rmp\""));
	assert_non_null(strstr(err, "omega2_rpm"));
	assert_int_equal(fit_map_parse(&m, "tob_nm", err), -1);
	assert_non_null(strstr(err, "expected LOGICAL=COLUMN"));
	assert_int_equal(fit_map_parse(&m, "=x", err), -1);
	const char *p = rf_write("m.csv", "time,bit_speed_rpm,torque\n1500,60,1\n2500,-30,2\n");
	const struct fit_col cols[] = {
		{ FQ_T, "t_s", true, false },
		{ FQ_OMEGA2, "omega2_rad_s", true, false },
		{ FQ_TOB, "tob_nm", false, false },
	};
	struct fit_csv t;
	assert_int_equal(fit_map_read(&m, "severity", p, cols, 3, &t, err), 0);
	assert_true(fabs(t.col[0][0] - 1.5) < 1e-12);               /* ms -> s */
	assert_true(fabs(t.col[1][0] - 2 * M_PI) < 1e-12);          /* RPM -> rad/s */
	assert_true(fabs(t.col[1][1] + M_PI) < 1e-12);
	assert_null(t.col[2]); /* optional default column absent */
	fit_csv_free(&t);
	/* a mapped column is required: a typo in its name is an error */
	assert_int_equal(fit_map_parse(&m, "tob_nm=torq", err), 0);
	assert_int_equal(fit_map_read(&m, "severity", p, cols, 3, &t, err), -1);
	assert_non_null(strstr(err, ":1: column torq (tob_nm): no such column"));
	/* a mapping the verb does not read is refused */
	fit_map_init(&m);
	assert_int_equal(fit_map_parse(&m, "windup_deg=w", err), 0);
	assert_int_equal(fit_map_read(&m, "severity", p, cols, 3, &t, err), -2);
	assert_non_null(strstr(err, "rigfit severity does not read windup"));
	rf_cleanup();
}

static int run(const char *args, char **out, char **err)
{
	char cmd[2048];
	snprintf(cmd, sizeof cmd, "%s %s", RIGFIT_BIN, args);
	return rf_run(cmd, out, err);
}

static void expect_status(const char *args, int status, const char *in_stderr)
{
	char *out, *err;
	int st = run(args, &out, &err);
	if (st != status || (in_stderr && !strstr(err, in_stderr)))
		fail_msg("rigfit %s: status %d (want %d), stderr \"%s\" (want \"%s\")", args, st,
			 status, err, in_stderr ? in_stderr : "");
	free(out);
	free(err);
}

static void test_program(void **state)
{
	(void)state;
	char args[1024];
	expect_status("--help", 0, NULL);
	expect_status("severity --help", 0, NULL);
	expect_status("decay --help", 0, NULL);
	expect_status("", 2, "expected a plateau table");
	expect_status("--bogus x.csv", 2, NULL);
	expect_status("a.csv b.csv", 2, "expected one file");
	expect_status("--min-rpm -3 x.csv", 2, "--min-rpm: expected a number in [0, 100000]");
	expect_status("severity --map foo=bar x.csv", 2, "unknown logical name \"foo\"");
	expect_status("decay --signal torque x.csv", 2, "--signal: expected omega2 or windup");
	expect_status("/nonexistent/p.csv", 2, "/nonexistent/p.csv: cannot open");
	const char *p = rf_write("bad.csv", "# x\nplateau,wob_n,omega2_rad_s,tob_nm\n0,20,10,0.04\n"
					    "1,20,x,0.04\n");
	snprintf(args, sizeof args, "%s", p);
	char want[256];
	snprintf(want, sizeof want, "rigfit: %s:4: column omega2_rad_s: expected a number, got \"x\"",
		 p);
	expect_status(args, 2, want);
	p = rf_write("empty.csv", "");
	snprintf(want, sizeof want, "rigfit: %s: empty file", p);
	expect_status(p, 2, want);
	snprintf(args, sizeof args, "severity %s", p);
	expect_status(args, 2, want);
	/* a header and no rows: no usable data */
	p = rf_write("norows.csv", "wob_n,omega2_rad_s,tob_nm\n");
	expect_status(p, 1, "no data rows");
	/* all plateaus dropped: the fit fails, each reason is listed */
	p = rf_write("dropped.csv", "plateau,wob_n,omega2_rad_s,tob_nm,complete\n"
				    "0,0.2,10,0.001,1\n1,20,0.2,0.05,1\n2,20,10,0.04,0\n"
				    "3,20,20,0.03,1\n");
	expect_status(p, 1, "plateau 0 (line 2): off bottom (WOB 0.2 N <= 1 N)");
	expect_status(p, 1, "plateau 1 (line 3): near zero speed (1.91 RPM < 10 RPM)");
	expect_status(p, 1, "plateau 2 (line 4): incomplete");
	expect_status(p, 1, "1 usable plateaus: at least 4 are needed");
	/* decay on a recording where the top drive never stops */
	p = rf_write("turning.csv", "t_s,omega2_meas_rad_s,omega1_meas_rad_s\n0,1,3\n0.01,1,3\n"
				    "0.02,1,3\n");
	snprintf(args, sizeof args, "decay %s", p);
	expect_status(args, 1, "the top drive is still turning at the end");
	/* times that go backwards are an input error */
	p = rf_write("back.csv", "t_s,omega2_meas_rad_s\n0,1\n1,2\n0.5,3\n");
	snprintf(args, sizeof args, "severity %s --window 0.1", p);
	snprintf(want, sizeof want, "%s:4: column t_s: 0.5 is not after the previous row's 1", p);
	expect_status(args, 2, want);
	rf_cleanup();
}

/* A plateau table the law fits: 12 exact plateaus of the default law. */
static const char *good_plateaus(void)
{
	char csv[4096] = "plateau,wob_n,omega2_rad_s,tob_nm\n";
	int id = 0;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 4; j++) {
			double F = 20 + 40 * i, w = 10 + 15 * j, R = w * 60 / (2 * M_PI);
			double tau = 0.07 * pow(F, 0.6) * pow(R, -0.49) * (1 - exp(-R / 5));
			size_t n = strlen(csv);
			snprintf(csv + n, sizeof csv - n, "%d,%g,%g,%.9g\n", id++, F, w, tau);
		}
	return rf_write("good.csv", csv);
}

/* A free decay every verb input would analyse: the top drive stops at 1 s,
 * the bit rings down at 0.64 Hz with zeta 0.011 (100 Hz rows). */
static const char *good_decay(void)
{
	static char csv[200000];
	size_t n = (size_t)snprintf(csv, sizeof csv, "t_s,omega2_meas_rad_s,omega1_meas_rad_s\n");
	for (int i = 0; i < 3000; i++) {
		double t = 0.01 * i, u = t - 1;
		double w = u < 0 ? 3 : exp(-0.0454 * u) * 2 * cos(4.013 * u);
		n += (size_t)snprintf(csv + n, sizeof csv - n, "%.2f,%.9g,%g\n", t, w, u < 0 ? 3.0 : 0.0);
	}
	return rf_write("decay.csv", csv);
}

/* Every verb judges its output before any work: a PNG into a directory
 * that is not there, into a directory, or with no name stops it at once
 * (nothing on stdout, no file), with the reason; exit 1 (2 for no name). */
static void test_outputs_first(void **state)
{
	(void)state;
	char sev[4096] = "t_s,omega2_meas_rad_s\n";
	for (int i = 0; i < 100; i++) {
		size_t n = strlen(sev);
		snprintf(sev + n, sizeof sev - n, "%.2f,%g\n", 0.01 * i, 10 + sin(i));
	}
	const char *in[3] = { good_plateaus(), rf_write("sev.csv", sev), good_decay() };
	static const char *const verb[3] = { "", "severity --window 0.5 ", "decay " };
	const char *dir = rf_tmp("dir");
	assert_int_equal(mkdir(dir, 0700), 0);
	for (int v = 0; v < 3; v++) {
		char args[1024], *out, *err;
		/* the same command without --png does the work */
		snprintf(args, sizeof args, "%s%s", verb[v], in[v]);
		assert_int_equal(run(args, &out, &err), 0);
		assert_true(strlen(out) > 100);
		free(out);
		free(err);
		const struct {
			const char *png;
			int status;
			const char *why;
		} bad[] = {
			{ "/nonexistent-dir/x.png", 1,
			  "rigfit: --png \"/nonexistent-dir/x.png\": cannot write in the directory "
			  "\"/nonexistent-dir\" (it does not exist: create it first)\n" },
			{ "/dev/null/x.png", 1, "cannot write in the directory \"/dev/null\" (not a "
						"directory)" },
			{ dir, 1, "\": a directory, not a file" },
			{ "''", 2, "rigfit: --png: an empty file name (name the PNG to write)\n" },
		};
		for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++)
			for (int json = 0; json < 2; json++) {
				snprintf(args, sizeof args, "%s%s --png %s%s", verb[v], in[v], bad[b].png,
					 json ? " --json" : "");
				int st = run(args, &out, &err);
				if (st != bad[b].status || !strstr(err, bad[b].why) || *out)
					fail_msg("rigfit %s: status %d (want %d), stdout \"%.200s\" (want "
						 "none), stderr \"%s\" (want \"%s\")", args, st,
						 bad[b].status, out, err, bad[b].why);
				free(out);
				free(err);
			}
	}
	assert_int_equal(access("/nonexistent-dir", F_OK), -1);
	assert_int_equal(rmdir(dir), 0);
	rf_cleanup();
}

/* A plot without gnuplot: the report is complete, the plot error is clear,
 * the status is 1 (a file that was asked for was not written). */
static void test_missing_gnuplot(void **state)
{
	(void)state;
	const char *p = good_plateaus();
	char args[1024];
	snprintf(args, sizeof args, "%s --png %s", p, rf_tmp("plot.png"));
	char *out, *err, cmd[2048];
	snprintf(cmd, sizeof cmd, "RIGFIT_GNUPLOT=/nonexistent/gnuplot %s %s", RIGFIT_BIN, args);
	assert_int_equal(rf_run(cmd, &out, &err), 1);
	assert_non_null(strstr(err, "plot: /nonexistent/gnuplot not found (install gnuplot-nox)"));
	assert_non_null(strstr(out, "[rock]\n"));
	assert_non_null(strstr(out, "weights: none (a plateau has no sample count (n_load))"));
	free(out);
	free(err);
	rf_cleanup();
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_reader_refusals),
		cmocka_unit_test(test_reader_reads),
		cmocka_unit_test(test_reader_preamble),
		cmocka_unit_test(test_sparse_recording),
		cmocka_unit_test(test_missing_column_hint),
		cmocka_unit_test(test_mapping),
		cmocka_unit_test(test_program),
		cmocka_unit_test(test_outputs_first),
		cmocka_unit_test(test_missing_gnuplot),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
