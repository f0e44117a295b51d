/*
 * test_cfg_corpus.c - every program that reads the rig's configuration
 * refuses every malformed file of tests/cfg/corpus/ the same way, and
 * starts nothing (issue 9, "Bad input - Configuration").
 *
 * The corpus: each tests/cfg/corpus/NAME.ini is corpus/valid.ini with ONE
 * defect, and says so in its first two lines:
 *     ; defect: what is wrong
 *     ; expect: LINE: SUBJECT: PROBLEM
 * LINE is the line the error must name (0: a problem of the whole file,
 * named "FILE: PROBLEM"), SUBJECT the section.key or [section] it must
 * name ("" for a line that has none), PROBLEM a fragment of the reason.
 * Tokens in the body are replaced when the test writes the file out:
 * @DIR@ (the test's private directory), @INSTANCE@ (its private bus
 * instance), @NUL@ (a 0x00 byte), @ESC@ (0x1b), @JUNK@ (the 10 bytes
 * 7f 45 4c 46 02 01 01 00 ff fe: an ELF header), @HUGE@ (1 MiB of digits).
 * Comment lines (';' first) are copied as they are. Cases that cannot be a
 * committed file are in `generated` below: an empty file, a missing file,
 * a directory, /dev/zero (a line without end).
 *
 * For every case and every program (rigsim, rigsim --offline, rtloop,
 * xbeed, stepperd, servod, loadcelld, rtctl, rigtune, rigfit) it asserts:
 * exit status exactly 2 (not killed, not crashed, not still running after
 * 15 s); stderr has
 * the line "PROG: FILE:LINE: SUBJECT: ...PROBLEM..." (or "PROG: FILE:
 * ...PROBLEM..."); and nothing was started: no /dev/shm object of the
 * test's instance, nothing new in the private directory the file points
 * every socket, pty link and CAN hub at. The programs of a case run side by
 * side (about 5 s for the whole corpus, 20-60 s under ASan on a loaded
 * 2-CPU VM).
 *
 * The control case: valid.ini itself is accepted by every program (their
 * --dump-config, and rtctl, rigtune and rigfit without any message naming
 * the file), so each refusal is the defect's and not the base's. The bus
 * instance and the paths are in the file, not in --set, so a defect in
 * [bus] or in a path is not hidden by an override.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/testutil.h"

#ifndef RIGSIM_BIN
#define RIGSIM_BIN "build/bin/rigsim"
#endif
#ifndef RTLOOP_BIN
#define RTLOOP_BIN "build/bin/rtloop"
#endif
#ifndef XBEED_BIN
#define XBEED_BIN "build/bin/xbeed"
#endif
#ifndef STEPPERD_BIN
#define STEPPERD_BIN "build/bin/stepperd"
#endif
#ifndef SERVOD_BIN
#define SERVOD_BIN "build/bin/servod"
#endif
#ifndef LOADCELLD_BIN
#define LOADCELLD_BIN "build/bin/loadcelld"
#endif
#ifndef RTCTL_BIN
#define RTCTL_BIN "build/bin/rtctl"
#endif
#ifndef RIGTUNE_BIN
#define RIGTUNE_BIN "build/bin/rigtune"
#endif
#ifndef RIGFIT_BIN
#define RIGFIT_BIN "build/bin/rigfit"
#endif

#define CORPUS "tests/cfg/corpus"
#define RUN_TIMEOUT_MS 15000 /* a refusal takes milliseconds; this only bounds a failure */
#define HUGE_BYTES (1 << 20)
#define MAX_ARGS 12

/* A program and its arguments; "@F" is replaced by the file's path,
 * "@D" by the private directory. */
struct prog {
	const char *name; /* the prefix of its messages */
	const char *bin;
	const char *args[MAX_ARGS];
	const char *check_args[MAX_ARGS]; /* for valid.ini: a run that stops after loading */
	int check_rc; /* its exit status, -1: any but 2 (rigfit: the plateau file is absent) */
};

static const struct prog progs[] = {
	{ "rigsim", RIGSIM_BIN, { "-c", "@F" }, { "--dump-config", "-c", "@F" }, 0 },
	{ "rigsim", RIGSIM_BIN,
	  { "--offline", "-c", "@F", "--scenario", "config/scenarios/stickslip.scn" },
	  { "--offline", "--dump-config", "-c", "@F" }, 0 },
	{ "rtloop", RTLOOP_BIN, { "-c", "@F" }, { "--dump-config", "-c", "@F" }, 0 },
	{ "xbeed", XBEED_BIN, { "-c", "@F" }, { "--dump-config", "-c", "@F" }, 0 },
	{ "stepperd", STEPPERD_BIN, { "-c", "@F" }, { "--dump-config", "-c", "@F" }, 0 },
	{ "servod", SERVOD_BIN, { "-c", "@F" }, { "--dump-config", "-c", "@F" }, 0 },
	{ "loadcelld", LOADCELLD_BIN, { "-c", "@F" }, { "--dump-config", "-c", "@F" }, 0 },
	{ "rtctl", RTCTL_BIN, { "-c", "@F", "status" }, { "-c", "@F", "status" }, 1 },
	{ "rigtune", RIGTUNE_BIN, { "-c", "@F" }, { "-c", "@F" }, 0 },
	{ "rigfit", RIGFIT_BIN, { "@D/plateaus.csv", "-c", "@F" }, { "@D/plateaus.csv", "-c", "@F" },
	  -1 },
};
#define NPROGS (sizeof progs / sizeof progs[0])

/* The cases that cannot be committed files. */
enum gen { GEN_EMPTY, GEN_MISSING, GEN_DIRECTORY, GEN_DEVZERO };
static const struct {
	const char *name, *what;
	enum gen kind;
	int line;
	const char *subject, *problem;
	const char *cli_problem; /* or the command line's refusal: PROG: -c "FILE": ... */
} generated[] = {
	{ "empty", "an empty file (0 bytes)", GEN_EMPTY, 0, "", "empty file (0 bytes)", NULL },
	{ "missing", "a file that does not exist", GEN_MISSING, 0, "",
	  "cannot open: No such file or directory", "cannot open: No such file or directory" },
	{ "directory", "a directory given as the file", GEN_DIRECTORY, 0, "", "is a directory",
	  "a directory" },
	{ "devzero", "/dev/zero: NUL bytes and no end of line", GEN_DEVZERO, 1, "",
	  "binary data (byte 0x00 at column 1)", "a character device, not a file" },
};
#define NGEN (sizeof generated / sizeof generated[0])

static char dir[96], instance[64], errpath[16][128];
_Static_assert(NPROGS <= 16, "one stderr file per program");
static char err_text[1 << 17];

/* ---- writing a case out ---------------------------------------------- */

struct expect {
	char name[64];
	char what[160];
	int line;        /* 0: no line; -1: the valid base */
	char subject[80];
	char problem[160];
	const char *cli_problem; /* NULL, or the command line's own refusal */
};

static void put(FILE *f, const char *s, size_t n)
{
	assert_int_equal(fwrite(s, 1, n, f), n);
}

/* Writes the body of a corpus file to path with its tokens replaced. */
static void write_case(const char *text, const char *path)
{
	FILE *f = fopen(path, "w");
	if (!f)
		fail_msg("%s: %s", path, strerror(errno));
	static const char junk[] = { 0x7f, 'E', 'L', 'F', 2, 1, 1, 0, (char)0xff, (char)0xfe };
	static const struct {
		const char *tok;
		const char *bytes;
		size_t n;
	} tokens[] = {
		{ "@DIR@", dir, 0 },   { "@INSTANCE@", instance, 0 }, { "@NUL@", "\0", 1 },
		{ "@ESC@", "\x1b", 1 }, { "@JUNK@", junk, sizeof junk }, { "@HUGE@", NULL, 0 },
	};
	bool bol = true, comment = false;
	for (const char *p = text; *p;) {
		if (bol)
			comment = *p == ';';
		bol = *p == '\n';
		size_t t = 0;
		if (!comment && *p == '@')
			for (; t < sizeof tokens / sizeof tokens[0]; t++)
				if (!strncmp(p, tokens[t].tok, strlen(tokens[t].tok)))
					break;
		if (comment || *p != '@' || t == sizeof tokens / sizeof tokens[0]) {
			put(f, p++, 1);
			continue;
		}
		if (!tokens[t].bytes) {
			for (size_t i = 0; i < HUGE_BYTES; i++)
				assert_int_not_equal(fputc('0' + (int)(i % 10), f), EOF);
		} else {
			size_t n = tokens[t].n ? tokens[t].n : strlen(tokens[t].bytes);
			put(f, tokens[t].bytes, n);
		}
		p += strlen(tokens[t].tok);
	}
	assert_int_equal(fclose(f), 0);
}

/* Reads a corpus file's text (malloc'd) and its expectation. */
static char *read_case(const char *file, struct expect *e)
{
	FILE *f = fopen(file, "r");
	if (!f)
		fail_msg("%s: %s", file, strerror(errno));
	static char buf[1 << 16];
	size_t n = fread(buf, 1, sizeof buf - 1, f);
	assert_int_equal(ferror(f), 0);
	assert_true(feof(f)); /* corpus files are small */
	assert_int_equal(fclose(f), 0);
	buf[n] = '\0';
	char *text = strdup(buf);
	assert_non_null(text);
	const char *d = strstr(text, "; defect: "), *x = strstr(text, "\n; expect: ");
	if (strncmp(text, "; ", 2) || !x)
		fail_msg("%s: the first two lines must be \"; defect: ...\" and \"; expect: ...\"", file);
	if (d)
		snprintf(e->what, sizeof e->what, "%.*s", (int)strcspn(d + 10, "\n"), d + 10);
	x += strlen("\n; expect: ");
	if (!strncmp(x, "valid", 5)) {
		e->line = -1;
		return text;
	}
	char *end;
	e->line = (int)strtol(x, &end, 10);
	if (end == x || strncmp(end, ": ", 2))
		fail_msg("%s: \"; expect: LINE: SUBJECT: PROBLEM\"", file);
	x = end + 2;
	size_t sl = (size_t)(strstr(x, ": ") ? strstr(x, ": ") - x : 0);
	if (!strstr(x, ": ") || sl >= sizeof e->subject)
		fail_msg("%s: \"; expect: LINE: SUBJECT: PROBLEM\" (SUBJECT may be empty)", file);
	snprintf(e->subject, sizeof e->subject, "%.*s", (int)sl, x);
	x += sl + 2;
	snprintf(e->problem, sizeof e->problem, "%.*s", (int)strcspn(x, "\n"), x);
	assert_true(e->problem[0] != '\0');
	return text;
}

/* ---- running a program ----------------------------------------------- */

static void subst(const char *a, const char *file, char *out, size_t n)
{
	if (!strcmp(a, "@F"))
		snprintf(out, n, "%s", file);
	else if (!strncmp(a, "@D", 2))
		snprintf(out, n, "%s%s", dir, a + 2);
	else
		snprintf(out, n, "%s", a);
}

/* Starts one program on file, its stderr into errpath[i]. */
static pid_t spawn(size_t i, const char *const *args, const char *file)
{
	const struct prog *p = &progs[i];
	char argbuf[MAX_ARGS + 1][256];
	char *argv[MAX_ARGS + 2];
	size_t argc = 0;
	snprintf(argbuf[0], sizeof argbuf[0], "%s", p->bin);
	argv[argc++] = argbuf[0];
	for (size_t k = 0; k < MAX_ARGS && args[k]; k++) {
		subst(args[k], file, argbuf[k + 1], sizeof argbuf[k + 1]);
		argv[argc++] = argbuf[k + 1];
	}
	argv[argc] = NULL;
	pid_t parent = getpid();
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		tu_die_with_parent(parent);
		int null = open("/dev/null", O_RDWR);
		int e = open(errpath[i], O_WRONLY | O_CREAT | O_TRUNC, 0600);
		if (null < 0 || e < 0 || dup2(null, 0) < 0 || dup2(null, 1) < 0 || dup2(e, 2) < 0)
			_exit(126);
		execv(p->bin, argv);
		dprintf(2, "exec %s: %s\n", p->bin, strerror(errno));
		_exit(127);
	}
	return pid;
}

/* Waits for a spawned program until the deadline (ms since the batch
 * began); returns its exit status (-1: killed at the deadline or by a
 * signal, said in why); its stderr in err_text. */
static int collect(size_t i, pid_t pid, int deadline_ms, char *why, size_t nwhy)
{
	int st = tu_wait_child(pid, deadline_ms);
	snprintf(err_text, sizeof err_text, "%s", tu_file_text(errpath[i]));
	if (st == -1) {
		snprintf(why, nwhy, "still running after %d ms (killed): it started", deadline_ms);
		return -1;
	}
	if (WIFSIGNALED(st)) {
		snprintf(why, nwhy, "killed by signal %d (%s)", WTERMSIG(st), strsignal(WTERMSIG(st)));
		return -1;
	}
	snprintf(why, nwhy, "exit status %d", WEXITSTATUS(st));
	return WEXITSTATUS(st);
}

/* Whether a line of err_text starts with prefix and holds problem after it. */
static bool has_line(const char *prefix, const char *problem)
{
	for (const char *l = err_text; *l;) {
		size_t n = strcspn(l, "\n");
		if (n >= strlen(prefix) && !strncmp(l, prefix, strlen(prefix))) {
			char line[1024];
			snprintf(line, sizeof line, "%.*s", (int)n, l);
			if (strstr(line + strlen(prefix), problem))
				return true;
		}
		l += n;
		if (*l)
			l++;
	}
	return false;
}

/* What a refused run left behind: an object of our instance in /dev/shm
 * or anything in our directory but the cases themselves ("" when none). */
static void leftovers(char *out, size_t n)
{
	out[0] = '\0';
	size_t len = 0;
	char pre[80];
	snprintf(pre, sizeof pre, "%s.", instance);
	DIR *d = opendir("/dev/shm");
	assert_non_null(d);
	struct dirent *e;
	while ((e = readdir(d)))
		if (!strncmp(e->d_name, pre, strlen(pre)) && len + 80 < n)
			len += (size_t)snprintf(out + len, n - len, " /dev/shm/%s", e->d_name);
	assert_int_equal(closedir(d), 0);
	d = opendir(dir);
	assert_non_null(d);
	while ((e = readdir(d))) {
		const char *s = e->d_name;
		size_t sl = strlen(s);
		bool ours = !strcmp(s, ".") || !strcmp(s, "..") ||
			    (sl > 4 && !strcmp(s + sl - 4, ".ini"));
		if (!ours && len + 200 < n)
			len += (size_t)snprintf(out + len, n - len, " %s/%s", dir, s);
	}
	assert_int_equal(closedir(d), 0);
}

/* Removes whatever a run left (so one failure does not fail the rest). */
static void clean_leftovers(void)
{
	char pre[80];
	snprintf(pre, sizeof pre, "%s.", instance);
	DIR *d = opendir("/dev/shm");
	assert_non_null(d);
	struct dirent *e;
	while ((e = readdir(d)))
		if (!strncmp(e->d_name, pre, strlen(pre))) {
			char name[300];
			snprintf(name, sizeof name, "/%s", e->d_name);
			(void)shm_unlink(name); /* best effort: it is reported already */
		}
	assert_int_equal(closedir(d), 0);
	d = opendir(dir);
	assert_non_null(d);
	while ((e = readdir(d))) {
		size_t sl = strlen(e->d_name);
		if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..") ||
		    (sl > 4 && !strcmp(e->d_name + sl - 4, ".ini")))
			continue;
		char path[400];
		snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
		(void)unlink(path); /* best effort, as above */
	}
	assert_int_equal(closedir(d), 0);
}

static int failures;

/* Every program on one case, side by side (each refuses at once, so the
 * case takes as long as its slowest start-up; what one left behind is
 * judged after all have ended); a failure is printed and counted, the rest
 * of the programs and cases still run. */
static void check_case(const char *file, const struct expect *e)
{
	pid_t pids[NPROGS];
	for (size_t i = 0; i < NPROGS; i++)
		pids[i] = spawn(i, e->line < 0 ? progs[i].check_args : progs[i].args, file);
	int rcs[NPROGS];
	char whys[NPROGS][160], errs[NPROGS][4096];
	for (size_t i = 0; i < NPROGS; i++) {
		rcs[i] = collect(i, pids[i], RUN_TIMEOUT_MS, whys[i], sizeof whys[i]);
		snprintf(errs[i], sizeof errs[i], "%.4095s", err_text);
	}
	char left[2048];
	leftovers(left, sizeof left);
	for (size_t i = 0; i < NPROGS; i++) {
		const struct prog *p = &progs[i];
		char prefix[512];
		const char *why = whys[i];
		int rc = rcs[i];
		snprintf(err_text, sizeof err_text, "%s", errs[i]);
		bool ok;
		const char *want;
		char wantbuf[1024];
		if (e->line < 0) {
			/* the base: accepted, no message about the file */
			snprintf(prefix, sizeof prefix, "%s: %s", p->name, file);
			char cli[512];
			snprintf(cli, sizeof cli, "-c \"%s\"", file);
			ok = rc >= 0 && (p->check_rc < 0 || rc == p->check_rc) &&
			     !strstr(err_text, prefix) && !strstr(err_text, cli) && !left[0];
			snprintf(wantbuf, sizeof wantbuf, "accepted (exit %d, no \"%s\")", p->check_rc,
				 prefix);
			want = wantbuf;
		} else {
			if (e->line > 0)
				snprintf(prefix, sizeof prefix, "%s: %s:%d: %s%s", p->name, file,
					 e->line, e->subject, e->subject[0] ? ": " : "");
			else
				snprintf(prefix, sizeof prefix, "%s: %s: ", p->name, file);
			char cli[512], cli2[512];
			snprintf(cli, sizeof cli, "%s: -c \"%s\": ", p->name, file);
			snprintf(cli2, sizeof cli2, "%s: %s: ", p->name, file);
			/* a path that is no file may be refused by the command line
			 * itself, before the loader: either form names the file */
			ok = rc == 2 && !left[0] &&
			     (has_line(prefix, e->problem) ||
			      (e->cli_problem && (has_line(cli, e->cli_problem) ||
						  has_line(cli2, e->cli_problem))));
			snprintf(wantbuf, sizeof wantbuf, "exit 2, a line \"%s...%s...\", nothing started",
				 prefix, e->problem);
			want = wantbuf;
		}
		if (!ok) {
			failures++;
			print_error("FAIL %s (%s) with %s %s:\n  want: %s\n  got:  %s%s%s\n  stderr:\n%.2000s\n",
				    e->name, e->what, p->name, p->args[0], want, why,
				    left[0] ? "; left behind (by one of them):" : "", left, err_text);
		}
	}
	if (left[0])
		clean_leftovers();
}

static int by_name(const struct dirent **a, const struct dirent **b)
{
	return strcmp((*a)->d_name, (*b)->d_name);
}

static int ini_only(const struct dirent *d)
{
	size_t n = strlen(d->d_name);
	return n > 4 && !strcmp(d->d_name + n - 4, ".ini");
}

static void test_corpus_refused_by_every_program(void **state)
{
	(void)state;
	struct dirent **names;
	int n = scandir(CORPUS, &names, ini_only, by_name);
	if (n < 0)
		fail_msg("%s: %s (run from the top of the tree)", CORPUS, strerror(errno));
	int cases = 0;
	bool have_valid = false;
	for (int i = 0; i < n; i++) {
		char src[400], dst[400];
		snprintf(src, sizeof src, "%s/%s", CORPUS, names[i]->d_name);
		struct expect e = { .line = 0 };
		snprintf(e.name, sizeof e.name, "%.*s", (int)(strlen(names[i]->d_name) - 4),
			 names[i]->d_name);
		char *text = read_case(src, &e);
		snprintf(dst, sizeof dst, "%s/%s", dir, names[i]->d_name);
		write_case(text, dst);
		free(text);
		check_case(dst, &e);
		if (e.line < 0)
			have_valid = true;
		else
			cases++;
		if (!strcmp(e.name, "huge-line") && unlink(dst) < 0) /* 1 MiB: not kept */
			fail_msg("%s: %s", dst, strerror(errno));
		free(names[i]);
	}
	free(names);
	for (size_t g = 0; g < NGEN; g++) {
		char dst[400];
		struct expect e = { .line = generated[g].line };
		snprintf(e.name, sizeof e.name, "%s", generated[g].name);
		snprintf(e.what, sizeof e.what, "%s", generated[g].what);
		snprintf(e.subject, sizeof e.subject, "%s", generated[g].subject);
		snprintf(e.problem, sizeof e.problem, "%s", generated[g].problem);
		e.cli_problem = generated[g].cli_problem;
		snprintf(dst, sizeof dst, "%s/%s.ini", dir, generated[g].name);
		switch (generated[g].kind) {
		case GEN_EMPTY: {
			FILE *f = fopen(dst, "w");
			assert_non_null(f);
			assert_int_equal(fclose(f), 0);
			break;
		}
		case GEN_MISSING: break;
		case GEN_DIRECTORY: assert_int_equal(mkdir(dst, 0700), 0); break;
		case GEN_DEVZERO: snprintf(dst, sizeof dst, "/dev/zero"); break;
		}
		check_case(dst, &e);
		if (generated[g].kind == GEN_DIRECTORY)
			assert_int_equal(rmdir(dst), 0);
		cases++;
	}
	fprintf(stderr, "corpus: %d malformed cases x %zu programs, %d failed\n", cases, NPROGS,
		failures);
	assert_true(have_valid);
	assert_true(cases >= 30);
	assert_int_equal(failures, 0);
}

static void remove_dir(void)
{
	DIR *d = opendir(dir);
	if (!d)
		return;
	struct dirent *e;
	while ((e = readdir(d))) {
		if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
			continue;
		char path[400];
		snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
		if (unlink(path) < 0 && rmdir(path) < 0)
			fprintf(stderr, "test_cfg_corpus: cannot remove %s: %s\n", path, strerror(errno));
	}
	closedir(d);
	if (rmdir(dir) < 0)
		fprintf(stderr, "test_cfg_corpus: cannot remove %s: %s\n", dir, strerror(errno));
	for (size_t i = 0; i < NPROGS; i++)
		if (unlink(errpath[i]) < 0 && errno != ENOENT)
			fprintf(stderr, "test_cfg_corpus: cannot remove %s: %s\n", errpath[i],
				strerror(errno));
}

int main(void)
{
	snprintf(instance, sizeof instance, "%s", tu_instance("cfgc"));
	snprintf(dir, sizeof dir, "/tmp/cfgc.%d", (int)getpid());
	for (size_t i = 0; i < NPROGS; i++)
		snprintf(errpath[i], sizeof errpath[i], "/tmp/cfgc.%d.%zu.stderr", (int)getpid(), i);
	if (mkdir(dir, 0700) < 0) {
		fprintf(stderr, "test_cfg_corpus: mkdir %s: %s\n", dir, strerror(errno));
		return 1;
	}
	atexit(remove_dir);
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_corpus_refused_by_every_program),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
