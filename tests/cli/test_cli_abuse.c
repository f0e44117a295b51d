/*
 * test_cli_abuse.c - every program and every verb given bad command lines
 * and bad files (issue 9, "Bad input"): no arguments; "" in every
 * position; oversized arguments; binary bytes, invalid UTF-8 and escape
 * sequences; option values missing at the end; unknown and repeated
 * options; missing files, directories, /dev/null, an unreadable file
 * (the child drops to nobody when the test runs as root) and a FIFO given
 * as files; numbers out of range or with junk; output paths in missing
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
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "tests/testutil.h"

#if !defined(RIGSIM_BIN) || !defined(RTLOOP_BIN) || !defined(XBEED_BIN) ||                       \
	!defined(STEPPERD_BIN) || !defined(SERVOD_BIN) || !defined(LOADCELLD_BIN) ||             \
	!defined(RTCTL_BIN) || !defined(RIGTUNE_BIN) || !defined(RIGFIT_BIN)
#error "tests/cli/cli_tests.mk passes every program's path (RIGSIM_BIN ... RIGFIT_BIN)"
#endif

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

static char dir[256];           /* the test's private directory */
static char bin[9][PATH_MAX];   /* absolute program paths */
static const char *inst;        /* the private bus instance */
static char set_inst[64];       /* "bus.instance=<inst>" */
static char nosock[PATH_MAX];   /* rtctl's socket: nothing listens there */
static char *big;               /* BIG_ARG x 'A' */
static char *big_dash;          /* "--" + BIG_ARG - 2 x 'A' */
static char *big_set;           /* "bus.instance=" + 'A'... */
static char *big_kv;            /* "control.wob_setpoint_n=" + '1'... */
static char *big_path;          /* "/tmp/AAAA...": a path too long */
static char bytes[256];         /* 0x01..0xff */
static const char *esc = "\x1b[31mred\x1b[0m\x1b]0;title\x07\x1b[2J";
static const char *bad_utf8 = "\xc3\x28\xa0\xa1\xe2\x28\xa1\xf0\x28\x8c\xbc\xfe\xff\xc0\xaf";
static char f_missing[PATH_MAX], f_dir[PATH_MAX], f_fifo[PATH_MAX], f_unread[PATH_MAX];
static char f_bigline[PATH_MAX], f_random[PATH_MAX], f_min[PATH_MAX], f_scn[PATH_MAX];
static char f_hdr[PATH_MAX], f_plateaus[PATH_MAX], f_nodir[PATH_MAX], f_nodir_esc[PATH_MAX];
static const char *f_null = "/dev/null";

enum { RIGSIM, RTLOOP, XBEED, STEPPERD, SERVOD, LOADCELLD, RTCTL, RIGTUNE, RIGFIT };
static const char *const names[] = { "rigsim",	"rtloop", "xbeed",   "stepperd", "servod",
				     "loadcelld", "rtctl",  "rigtune", "rigfit" };
static const char *const paths[] = { RIGSIM_BIN, RTLOOP_BIN, XBEED_BIN,	 STEPPERD_BIN, SERVOD_BIN,
				     LOADCELLD_BIN, RTCTL_BIN, RIGTUNE_BIN, RIGFIT_BIN };

static int failures, invocations;

/* ---- running one invocation ---- */

struct result {
	int status;     /* wait status */
	bool timed_out;
	char *out, *err;
	size_t nout, nerr;
};

static char *slurp(int fd, size_t *n)
{
	struct stat st;
	assert_int_equal(fstat(fd, &st), 0);
	*n = (size_t)st.st_size;
	char *b = malloc(*n + 1);
	assert_non_null(b);
	size_t got = 0;
	while (got < *n) {
		ssize_t r = pread(fd, b + got, *n - got, (off_t)got);
		assert_true(r > 0);
		got += (size_t)r;
	}
	b[*n] = '\0';
	return b;
}

static bool pgroup_alive(pid_t pg)
{
	return kill(-pg, 0) == 0 || errno == EPERM;
}

static void run(int prog, unsigned flags, const char *const *args, struct result *r)
{
	int fo = memfd_create("stdout", MFD_CLOEXEC), fe = memfd_create("stderr", MFD_CLOEXEC);
	assert_true(fo >= 0 && fe >= 0);
	size_t n = 0;
	while (args[n])
		n++;
	char **argv = calloc(n + 2, sizeof *argv);
	assert_non_null(argv);
	memcpy(&argv[0], &names[prog], sizeof argv[0]); /* execv takes char *const[] */
	memcpy(&argv[1], args, n * sizeof argv[0]);
	pid_t parent = getpid(), pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		setpgid(0, 0);
		int in = open("/dev/null", O_RDONLY);
		if (in < 0 || dup2(in, 0) < 0 || dup2(fo, 1) < 0 || dup2(fe, 2) < 0 || chdir(dir) < 0)
			_exit(126);
		if ((flags & F_NOBODY) && geteuid() == 0 &&
		    (setgroups(0, NULL) < 0 || setgid(65534) < 0 || setuid(65534) < 0))
			_exit(126);
		tu_die_with_parent(parent); /* after setuid, which clears it */
		/* SAN=1: LeakSanitizer's scan at exit triples a start-up; every
		 * 8th invocation keeps it (unless ASAN_OPTIONS says otherwise) */
		if (!getenv("ASAN_OPTIONS") && invocations % 8 != 0)
			setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
		execv(bin[prog], argv);
		_exit(127);
	}
	setpgid(pid, pid); /* either of us may win the race */
	free(argv);
	memset(r, 0, sizeof *r);
	int64_t t0 = bus_now_ns();
	for (;;) {
		pid_t w = waitpid(pid, &r->status, WNOHANG);
		assert_true(w >= 0);
		if (w == pid)
			break;
		if (bus_now_ns() - t0 > (int64_t)TIMEOUT_MS * 1000000) {
			r->timed_out = true;
			kill(-pid, SIGKILL);
			kill(pid, SIGKILL);
			assert_int_equal(waitpid(pid, &r->status, 0), pid);
			break;
		}
		tu_sleep_ms(1);
	}
	/* anything it started must be gone with it (gnuplot, a daemon's child) */
	if (!r->timed_out && pgroup_alive(pid)) {
		tu_sleep_ms(200);
		if (pgroup_alive(pid)) {
			kill(-pid, SIGKILL);
			r->timed_out = true; /* reported as "left running" below */
			r->status = -1;
		}
	}
	r->out = slurp(fo, &r->nout);
	r->err = slurp(fe, &r->nerr);
	close(fo);
	close(fe);
}

/* ---- /dev/shm before and after ---- */

#define SHM_MAX 512
struct shm_set {
	char name[SHM_MAX][80];
	size_t n;
};

/* names of the private instance and of the default one, "rtrig" */
static void shm_list(struct shm_set *s)
{
	s->n = 0;
	DIR *d = opendir("/dev/shm");
	assert_non_null(d);
	char pre[80];
	snprintf(pre, sizeof pre, "%s.", inst);
	for (struct dirent *e; (e = readdir(d));)
		if ((!strncmp(e->d_name, pre, strlen(pre)) || !strncmp(e->d_name, "rtrig.", 6)) &&
		    s->n < SHM_MAX && strlen(e->d_name) < sizeof s->name[0])
			strcpy(s->name[s->n++], e->d_name);
	closedir(d);
}

static bool shm_has(const struct shm_set *s, const char *name)
{
	for (size_t i = 0; i < s->n; i++)
		if (!strcmp(s->name[i], name))
			return true;
	return false;
}

/* ---- the checks ---- */

/* valid UTF-8 with no control byte but \n and \t (and no C1 control) */
static const char *unprintable(const char *s, size_t n)
{
	const unsigned char *p = (const unsigned char *)s;
	for (size_t i = 0; i < n;) {
		unsigned c = p[i];
		if (c < 0x80) {
			if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f)
				return "a control byte";
			i++;
			continue;
		}
		size_t len = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3
					  : c >= 0xf0 && c <= 0xf4	  ? 4
									  : 0;
		if (!len || i + len > n)
			return "invalid UTF-8";
		unsigned cp = c & (len == 2 ? 0x1f : len == 3 ? 0x0f : 0x07);
		for (size_t k = 1; k < len; k++) {
			if ((p[i + k] & 0xc0) != 0x80)
				return "invalid UTF-8";
			cp = cp << 6 | (p[i + k] & 0x3f);
		}
		if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff)) ||
		    (cp >= 0xd800 && cp <= 0xdfff))
			return "invalid UTF-8";
		if (cp >= 0x80 && cp <= 0x9f)
			return "a C1 control";
		i += len;
	}
	return NULL;
}

/* the command line, abbreviated and printable, for a failure message */
static void describe(int prog, const char *const *args, char *b, size_t n)
{
	size_t o = (size_t)snprintf(b, n, "%s", names[prog]);
	for (size_t i = 0; args[i] && o + 1 < n; i++) {
		o += (size_t)snprintf(b + o, n - o, " '");
		for (size_t k = 0; args[i][k] && o + 5 < n; k++) {
			unsigned char c = (unsigned char)args[i][k];
			if (k == 40) {
				o += (size_t)snprintf(b + o, n - o, "...(%zu bytes)", strlen(args[i]));
				break;
			}
			o += (size_t)snprintf(b + o, n - o, c >= 0x20 && c < 0x7f ? "%c" : "\\x%02x", c);
		}
		if (o + 1 < n)
			o += (size_t)snprintf(b + o, n - o, "'");
	}
}

static void check(int line, enum want want, unsigned flags, int prog, const char *const *args)
{
	struct shm_set before, after;
	shm_list(&before);
	struct result r;
	run(prog, flags, args, &r);
	invocations++;
	shm_list(&after);

	char why[512] = "";
	size_t w = 0;
#define WHY(...) (w += (size_t)snprintf(why + w, w < sizeof why ? sizeof why - w : 0, __VA_ARGS__))
	const size_t nl = strlen(names[prog]);
	if (r.timed_out && r.status == -1)
		WHY("left a process running after it exited; ");
	else if (r.timed_out)
		WHY("still running after %d s (killed); ", TIMEOUT_MS / 1000);
	else if (WIFSIGNALED(r.status))
		WHY("killed by signal %d (%s); ", WTERMSIG(r.status), strsignal(WTERMSIG(r.status)));
	else if (WIFEXITED(r.status)) {
		int st = WEXITSTATUS(r.status);
		bool ok = want == W_VALID   ? st == 0 || st == 1
			  : want == W_ERROR ? st == 1 || st == 2
					    : st == (int)want;
		if (!ok)
			WHY("exit status %d, expected %s; ", st,
			    want == W_VALID   ? "0 or 1"
			    : want == W_ERROR ? "1 or 2"
			    : want == W_USAGE ? "2 (usage)"
					      : "1 (runtime failure)");
		if (st >= 126)
			WHY("(could not be run); ");
	}
	if (want != W_VALID && r.nerr == 0)
		WHY("nothing on stderr; ");
	if (r.nerr > 0 &&
	    (strncmp(r.err, names[prog], nl) != 0 || (r.err[nl] != ':' && r.err[nl] != ' ')))
		WHY("stderr does not start with \"%s:\"; ", names[prog]);
	if (r.nerr > ERR_MAX)
		WHY("%zu bytes on stderr (at most %d); ", r.nerr, ERR_MAX);
	if (r.nout > OUT_MAX)
		WHY("%zu bytes on stdout (at most %d); ", r.nout, OUT_MAX);
	const char *u = unprintable(r.err, r.nerr);
	if (u)
		WHY("%s on stderr; ", u);
	if (strstr(r.err, "Sanitizer") || strstr(r.err, "runtime error:"))
		WHY("a sanitizer report; ");
	for (size_t i = 0; i < after.n; i++)
		if (!shm_has(&before, after.name[i])) {
			WHY("left /dev/shm/%s; ", after.name[i]);
			char p[128];
			snprintf(p, sizeof p, "/dev/shm/%s", after.name[i]);
			unlink(p);
		}
#undef WHY
	if (why[0]) {
		char cmd[600];
		describe(prog, args, cmd, sizeof cmd);
		char head[300];
		size_t k = 0;
		for (size_t i = 0; i < r.nerr && k + 5 < sizeof head && r.err[i] != '\n'; i++) {
			unsigned char c = (unsigned char)r.err[i];
			k += (size_t)snprintf(head + k, sizeof head - k,
					      c >= 0x20 && c < 0x7f ? "%c" : "\\x%02x", c);
		}
		head[k] = '\0';
		print_error("line %d: %s\n    %s\n    stderr: %s\n", line, cmd, why, head);
		failures++;
	}
	free(r.out);
	free(r.err);
}

#define T(want, flags, prog, ...) check(__LINE__, want, flags, prog, (const char *const[]){ __VA_ARGS__, NULL })
#define T0(want, flags, prog) check(__LINE__, want, flags, prog, (const char *const[]){ NULL })

/* ---- fixtures ---- */

static void write_file(const char *path, const void *p, size_t n)
{
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
	assert_true(fd >= 0);
	tu_write_all(fd, p, n);
	assert_int_equal(close(fd), 0);
}

static char *repeat(const char *prefix, char c, size_t total)
{
	char *s = malloc(total + 1);
	assert_non_null(s);
	size_t l = strlen(prefix);
	memcpy(s, prefix, l);
	memset(s + l, c, total - l);
	s[total] = '\0';
	return s;
}

static void path_in(char *dst, const char *name)
{
	assert_true((size_t)snprintf(dst, PATH_MAX, "%s/%s", dir, name) < PATH_MAX);
}

static int setup(void **state)
{
	(void)state;
	for (int i = 0; i < 9; i++)
		assert_non_null(realpath(paths[i], bin[i]));
	inst = tu_instance("abuse");
	snprintf(set_inst, sizeof set_inst, "bus.instance=%s", inst);
	snprintf(dir, sizeof dir, "/tmp/rtrig-abuse-%d-XXXXXX", (int)getpid());
	assert_non_null(mkdtemp(dir));
	assert_int_equal(chmod(dir, 0755), 0); /* nobody may look in (F_NOBODY) */
	path_in(nosock, "no.sock");
	big = repeat("", 'A', BIG_ARG);
	big_dash = repeat("--", 'A', BIG_ARG);
	big_set = repeat("bus.instance=", 'A', BIG_ARG);
	big_kv = repeat("control.wob_setpoint_n=", '1', BIG_ARG);
	big_path = repeat("/tmp/", 'A', BIG_ARG);
	for (int i = 1; i < 256; i++)
		bytes[i - 1] = (char)i;
	bytes[255] = '\0';

	path_in(f_missing, "missing.ini");
	path_in(f_dir, "adir");
	assert_int_equal(mkdir(f_dir, 0755), 0);
	path_in(f_fifo, "fifo");
	assert_int_equal(mkfifo(f_fifo, 0644), 0);
	path_in(f_unread, "unreadable");
	write_file(f_unread, "[bus]\n", 6);
	assert_int_equal(chmod(f_unread, 0), 0);
	/* 1 MiB on one line, and 1 MiB of random bytes (NULs included) */
	char *line = repeat("[bus]\ninstance=", 'A', BIG_FILE);
	path_in(f_bigline, "bigline");
	write_file(f_bigline, line, BIG_FILE);
	free(line);
	unsigned char *rnd = malloc(BIG_FILE);
	assert_non_null(rnd);
	uint64_t x = 0x9e3779b97f4a7c15u;
	for (size_t i = 0; i < BIG_FILE; i++) {
		x ^= x << 13, x ^= x >> 7, x ^= x << 17;
		rnd[i] = (unsigned char)x;
	}
	path_in(f_random, "random");
	write_file(f_random, rnd, BIG_FILE);
	free(rnd);
	/* a valid minimal configuration on the private instance, a valid
	 * scenario, a header without rows, a valid plateau table */
	char ini[128];
	int n = snprintf(ini, sizeof ini, "[bus]\ninstance = %s\n", inst);
	path_in(f_min, "min.ini");
	write_file(f_min, ini, (size_t)n);
	static const char scn[] = "0 mode idle\n0.1 end\n";
	path_in(f_scn, "ok.scn");
	write_file(f_scn, scn, sizeof scn - 1);
	static const char hdr[] = "wob_n,omega2_rad_s,tob_nm\n";
	path_in(f_hdr, "header.csv");
	write_file(f_hdr, hdr, sizeof hdr - 1);
	char tab[4096];
	size_t o = (size_t)snprintf(tab, sizeof tab, "wob_n,omega2_rad_s,tob_nm,tob_std_nm\n");
	for (int i = 0; i < 4; i++)
		for (int k = 0; k < 4; k++) {
			double f = 20.0 + 20 * i, w = 4.0 + 8 * k, rpm = w * 60 / (2 * M_PI);
			double tob = 0.07 * pow(f, 0.6) * pow(rpm, -0.49) * (1 - exp(-rpm / 5)) *
				     (1 + 0.001 * ((i * 7 + k * 3) % 5 - 2));
			o += (size_t)snprintf(tab + o, sizeof tab - o, "%g,%g,%.9g,0.0001\n", f, w, tob);
		}
	path_in(f_plateaus, "plateaus.csv");
	write_file(f_plateaus, tab, o);
	snprintf(f_nodir, sizeof f_nodir, "%s/no/such/dir/out.csv", dir);
	snprintf(f_nodir_esc, sizeof f_nodir_esc, "%s/no\x1b[31m\xff/out.csv", dir);
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	char cmd[PATH_MAX + 16];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	int st;
	free(tu_run(cmd, &st));
	free(big);
	free(big_dash);
	free(big_set);
	free(big_kv);
	free(big_path);
	return 0;
}

static void verdict(const char *what, int before_failures, int before_inv)
{
	print_message("%s: %d invocations, %d failed\n", what, invocations - before_inv,
		      failures - before_failures);
	assert_int_equal(failures - before_failures, 0);
}

/* ---- the daemons and rigsim: rt_cli and their own options ---- */

static void common_config_cases(int p)
{
	/* -c and its value in every bad form */
	T(W_USAGE, 0, p, "-c");
	T(W_USAGE, 0, p, "-c", "");
	T(W_USAGE, 0, p, "-c", f_missing);
	T(W_USAGE, 0, p, "-c", f_dir);
	T(W_USAGE, 0, p, "-c", f_null);
	T(W_USAGE, 0, p, "-c", f_fifo);
	T(W_USAGE, F_NOBODY, p, "-c", f_unread);
	T(W_USAGE, 0, p, "-c", f_bigline);
	T(W_USAGE, 0, p, "-c", f_random);
	T(W_USAGE, 0, p, "-c", big);
	T(W_USAGE, 0, p, "-c", big_path);
	T(W_USAGE, 0, p, "-c", bytes);
	T(W_USAGE, 0, p, "-c", esc);
	T(W_USAGE, 0, p, "-c", bad_utf8);
	T(W_USAGE, 0, p, "--config=");
	T(W_USAGE, 0, p, "-c", f_min, "-c", f_min);
	/* options */
	T(W_USAGE, 0, p, "");
	T(W_USAGE, 0, p, "--bogus");
	T(W_USAGE, 0, p, "--bogus=1");
	T(W_USAGE, 0, p, "-x");
	T(W_USAGE, 0, p, "--help=yes");
	T(W_USAGE, 0, p, "--dump-config=yes");
	T(W_USAGE, 0, p, big);
	T(W_USAGE, 0, p, big_dash);
	T(W_USAGE, 0, p, bytes);
	T(W_USAGE, 0, p, esc);
	T(W_USAGE, 0, p, bad_utf8);
	T(W_USAGE, 0, p, "-c", f_min, "stray");
	T(W_USAGE, 0, p, "-c", f_min, "--", big);
	/* --set */
	T(W_USAGE, 0, p, "-c", f_min, "--set");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "=");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "bus.instance=");
	T(W_USAGE, 0, p, "-c", f_min, "--set", big);
	T(W_USAGE, 0, p, "-c", f_min, "--set", big_set);
	T(W_USAGE, 0, p, "-c", f_min, "--set", big_kv);
	T(W_USAGE, 0, p, "-c", f_min, "--set", bytes);
	T(W_USAGE, 0, p, "-c", f_min, "--set", esc);
	T(W_USAGE, 0, p, "-c", f_min, "--set", "bus.instance=\x1b[31m");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "control.wob_setpoint_n=1e999");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "control.wob_setpoint_n=50x");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "control.wob_setpoint_n=-1");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "control.wob_setpoint_n=nan");
	T(W_USAGE, 0, p, "-c", f_min, "--set", "no_section=1");
	T(W_USAGE, 0, p, "--dump-config", "--set", "x");
	T(W_USAGE, 0, p, "--dump-config", "-c", f_fifo);
}

/* 257 --set options: one more than any program keeps */
static void too_many_sets(int p)
{
	static const char *many[2 * 300 + 4];
	size_t n = 0;
	many[n++] = "-c";
	many[n++] = f_min;
	for (int i = 0; i < 300; i++) {
		many[n++] = "--set";
		many[n++] = set_inst;
	}
	many[n] = NULL;
	check(__LINE__, W_USAGE, 0, p, many);
}

static void test_daemons(void **state)
{
	(void)state;
	int f0 = failures, i0 = invocations;
	const int progs[] = { RIGSIM, RTLOOP, XBEED, STEPPERD, SERVOD, LOADCELLD };
	for (size_t i = 0; i < sizeof progs / sizeof progs[0]; i++) {
		int p = progs[i];
		T0(W_USAGE, 0, p); /* no -c: none of them starts on the defaults */
		if (p == SERVOD || p == LOADCELLD) {
			/* xbeed's start (offline_daemon_start): a sample of it */
			T(W_USAGE, 0, p, "");
			T(W_USAGE, 0, p, "-c");
			T(W_USAGE, 0, p, "-c", f_fifo);
			T(W_USAGE, 0, p, "-c", f_random);
			T(W_USAGE, 0, p, "-c", big);
			T(W_USAGE, 0, p, big_dash);
			T(W_USAGE, 0, p, bytes);
			T(W_USAGE, 0, p, "-c", f_min, "-c", f_min);
			T(W_USAGE, 0, p, "-c", f_min, "--set", big_set);
			T(W_USAGE, 0, p, "-c", f_min, "--set", esc);
			continue;
		}
		common_config_cases(p);
		too_many_sets(p);
	}
	verdict("daemons and rigsim", f0, i0);
}

static void test_rtloop(void **state)
{
	(void)state;
	int f0 = failures, i0 = invocations;
	const int p = RTLOOP;
	/* --period-us: junk, out of range, overflow, missing, repeated, misplaced */
	const char *bad_period[] = { "", "x", "5", "100001", "1e3", "100x", "-100",
				     "99999999999999999999", " 100", bytes };
	for (size_t i = 0; i < sizeof bad_period / sizeof bad_period[0]; i++)
		T(W_USAGE, 0, p, "--latency-test", "--period-us", bad_period[i]);
	T(W_USAGE, 0, p, "--latency-test", "--period-us", big);
	T(W_USAGE, 0, p, "--latency-test", "--period-us");
	T(W_USAGE, 0, p, "--latency-test", "--period-us", "1000", "--period-us", "1000");
	T(W_USAGE, 0, p, "-c", f_min, "--period-us", "1000");
	const char *bad_dur[] = { "", "0", "-1", "nan", "inf", "1e999", "86401", "1s", bytes };
	for (size_t i = 0; i < sizeof bad_dur / sizeof bad_dur[0]; i++)
		T(W_USAGE, 0, p, "--latency-test", "--duration", bad_dur[i]);
	T(W_USAGE, 0, p, "--latency-test", "--duration", big);
	T(W_USAGE, 0, p, "--latency-test", "--duration");
	T(W_USAGE, 0, p, "--latency-test", "--duration", "1", "--duration", "1");
	T(W_USAGE, 0, p, "--latency-test", "--priority", "x");
	T(W_USAGE, 0, p, "--latency-test", "--priority", "100");
	T(W_USAGE, 0, p, "--latency-test", "--priority", big);
	T(W_USAGE, 0, p, "--latency-test", "--cpu", "-2");
	T(W_USAGE, 0, p, "--latency-test", "--cpu", big);
	T(W_USAGE, 0, p, "--latency-test", "--cpu", bytes);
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
	check(__LINE__, W_USAGE, 0, p, many);
	/* --inputs: every kind of bad file */
	const char *bad_in[] = { "", f_missing, f_dir, f_null, f_fifo, big, bytes };
	for (size_t i = 0; i < sizeof bad_in / sizeof bad_in[0]; i++)
		T(W_USAGE, 0, p, "--latency-test", "--duration", "0.1", "--inputs", bad_in[i]);
	T(W_USAGE, F_NOBODY, p, "--latency-test", "--duration", "0.1", "--inputs", f_unread);
	/* regular files that are no recording: refused before the test runs */
	T(W_ERROR, 0, p, "--latency-test", "--duration", "0.1", "--inputs", f_random);
	T(W_ERROR, 0, p, "--latency-test", "--duration", "0.1", "--inputs", f_bigline);
	T(W_ERROR, 0, p, "--latency-test", "--duration", "0.1", "--inputs", f_hdr);
	T(W_USAGE, 0, p, "--latency-test", "--inputs");
	T(W_USAGE, 0, p, "--latency-test", "-c", f_fifo);
	verdict("rtloop", f0, i0);
}

static void test_rigsim(void **state)
{
	(void)state;
	int f0 = failures, i0 = invocations;
	const int p = RIGSIM;
	T(W_USAGE, 0, p, "--offline");
	T(W_USAGE, 0, p, "--offline", "--scenario");
	const char *bad_scn[] = { "", f_missing, f_dir, f_null, f_fifo, f_random, f_bigline, f_hdr,
				  big, big_path, bytes, esc };
	for (size_t i = 0; i < sizeof bad_scn / sizeof bad_scn[0]; i++)
		T(W_USAGE, 0, p, "--offline", "--scenario", bad_scn[i]);
	T(W_USAGE, F_NOBODY, p, "--offline", "--scenario", f_unread);
	T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "--scenario", f_scn);
	T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "-c", f_fifo);
	const char *bad_dec[] = { "", "0", "-1", "x", "1000001", "99999999999999999999", "1.5" };
	for (size_t i = 0; i < sizeof bad_dec / sizeof bad_dec[0]; i++)
		T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "--decimate", bad_dec[i]);
	T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "--decimate", big);
	T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "--decimate");
	T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "--out");
	T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "--out", "");
	T(W_USAGE, 0, p, "--offline", "--scenario", f_scn, "--out", "a.csv", "--out", "b.csv");
	/* outputs that cannot be created: a runtime failure, said before the run */
	T(W_FAIL, 0, p, "--offline", "--scenario", f_scn, "--out", f_nodir);
	T(W_FAIL, 0, p, "--offline", "--scenario", f_scn, "--out", f_nodir_esc);
	T(W_FAIL, 0, p, "--offline", "--scenario", f_scn, "--out", f_dir);
	T(W_FAIL, 0, p, "--offline", "--scenario", f_scn, "--plateaus", f_nodir);
	T(W_FAIL, 0, p, "--offline", "--scenario", f_scn, "--out", big_path);
	/* offline options without --offline */
	T(W_USAGE, 0, p, "-c", f_min, "--scenario", f_scn);
	T(W_USAGE, 0, p, "-c", f_min, "--json");
	verdict("rigsim", f0, i0);
}

/* ---- rtctl ---- */

#define G "--instance", inst, "--socket", nosock

static void test_rtctl(void **state)
{
	(void)state;
	int f0 = failures, i0 = invocations;
	const int p = RTCTL;
	/* global options and the verb's position */
	T0(W_USAGE, 0, p);
	T(W_USAGE, 0, p, "");
	T(W_USAGE, 0, p, big);
	T(W_USAGE, 0, p, bytes);
	T(W_USAGE, 0, p, esc);
	T(W_USAGE, 0, p, bad_utf8);
	T(W_USAGE, 0, p, "--bogus", "status");
	T(W_USAGE, 0, p, big_dash, "status");
	T(W_USAGE, 0, p, "-c");
	T(W_USAGE, 0, p, "--instance");
	T(W_USAGE, 0, p, "--socket");
	T(W_USAGE, 0, p, G);
	const char *bad_cfg[] = { "", f_missing, f_dir, f_null, f_fifo, f_random, f_bigline, big,
				  big_path, bytes };
	for (size_t i = 0; i < sizeof bad_cfg / sizeof bad_cfg[0]; i++)
		T(W_USAGE, 0, p, "-c", bad_cfg[i], G, "status");
	T(W_USAGE, F_NOBODY, p, "-c", f_unread, G, "status");
	T(W_USAGE, 0, p, "-c", f_min, "-c", f_min, G, "status");
	T(W_USAGE, 0, p, "--instance", "", "--socket", nosock, "status");
	T(W_USAGE, 0, p, "--instance", big, "--socket", nosock, "status");
	T(W_USAGE, 0, p, "--instance", bytes, "--socket", nosock, "status");
	T(W_USAGE, 0, p, "--instance", "a", G, "status");
	T(W_USAGE, 0, p, "--instance", inst, "--socket", big, "estop");
	T(W_FAIL, 0, p, "--instance", inst, "--socket", "", "estop");
	T(W_FAIL, 0, p, "--instance", inst, "--socket", f_dir, "estop");
	T(W_FAIL, 0, p, "--instance", inst, "--socket", f_min, "estop");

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
		T(rec ? W_FAIL : W_USAGE, 0, p, G, vb, big);
		if (!rec)
			T(!strcmp(vb, "get") ? W_FAIL : W_USAGE, 0, p, G, vb, esc);
		T(rec ? W_FAIL : W_USAGE, 0, p, G, vb, bytes); /* holds '/': no such directory */
		T(!strcmp(vb, "get") ? W_FAIL : W_USAGE, 0, p, G, vb, "--bogus");
		T(W_USAGE, 0, p, G, vb, big_dash);
	}

	/* record */
	const char *rec = "rec.csv";
	T(W_USAGE, 0, p, G, "record", rec, "--duration");
	const char *bad_secs[] = { "", "0", "-1", "nan", "inf", "1e999", "1e300", "x", "1s", bytes };
	for (size_t i = 0; i < sizeof bad_secs / sizeof bad_secs[0]; i++)
		T(W_USAGE, 0, p, G, "record", rec, "--duration", bad_secs[i]);
	T(W_USAGE, 0, p, G, "record", rec, "--duration", big);
	T(W_USAGE, 0, p, G, "record", rec, "--duration", "1", "--duration", "1");
	T(W_USAGE, 0, p, G, "record", rec, "--priority");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "0");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "100");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "1x");
	T(W_USAGE, 0, p, G, "record", rec, "--priority", big);
	T(W_USAGE, 0, p, G, "record", rec, "--priority", "1", "--priority", "1");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", "xbee", "--channels", "ctl");
	/* an odd but valid file name: recorded (no channel here) and named in
	 * the summary quoted */
	T(W_VALID, 0, p, G, "record", esc, "--duration", "0.2");
	T(W_USAGE, 0, p, G, "record", rec, "--channels");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", "");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", ",");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", "xbee,bogus");
	T(W_USAGE, 0, p, G, "record", rec, "--channels", big);
	T(W_USAGE, 0, p, G, "record", rec, "--channels", bytes);
	T(W_USAGE, 0, p, G, "record", rec, "--channels", esc);
	T(W_USAGE, 0, p, G, "record", rec, rec);
	/* the output file: "" (usage), a missing directory, a directory, a
	 * path too long (runtime failures, said before recording anything) */
	T(W_USAGE, 0, p, G, "record", "");
	T(W_FAIL, 0, p, G, "record", f_nodir, "--duration", "1");
	T(W_FAIL, 0, p, G, "record", f_nodir_esc, "--duration", "1");
	T(W_FAIL, 0, p, G, "record", f_dir, "--duration", "1");
	T(W_FAIL, 0, p, G, "record", big_path, "--duration", "1");

	/* set and mode: KEY=VALUE forms (shape checked here, values by rtloop) */
	const char *bad_kv[] = { "", "=", "=1", "a=", "a", "a =1", "a= 1", "a=1\tb=2", "a=1\nget",
				 big };
	for (size_t i = 0; i < sizeof bad_kv / sizeof bad_kv[0]; i++) {
		T(W_USAGE, 0, p, G, "set", bad_kv[i]);
		T(W_USAGE, 0, p, G, "mode", "wob", bad_kv[i]);
	}
	T(W_USAGE, 0, p, G, "set", big_kv);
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
	const char *bad_count[] = { "", "0", "-1", "x", "1.5", "99999999999999999999", big };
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
	T(W_USAGE, 0, p, G, "sweep", "--timeout", big);
	T(W_FAIL, 0, p, G, "sweep", "--out", f_nodir);
	T(W_FAIL, 0, p, G, "sweep", "--out", f_dir);
	T(W_FAIL, 0, p, G, "sweep", "--record", f_nodir_esc);
	T(W_FAIL, 0, p, G, "sweep", "--out", big_path);

	/* run: the scenario in every bad form, then its options */
	const char *bad_scn[] = { f_missing, f_dir, f_null, f_fifo, f_random, f_bigline, f_hdr,
				  big_path, esc };
	for (size_t i = 0; i < sizeof bad_scn / sizeof bad_scn[0]; i++)
		T(W_USAGE, 0, p, G, "run", bad_scn[i]);
	T(W_USAGE, F_NOBODY, p, G, "run", f_unread);
	T(W_USAGE, 0, p, G, "run", f_scn, f_scn);
	T(W_USAGE, 0, p, G, "run", f_scn, "--record");
	T(W_USAGE, 0, p, G, "run", f_scn, "--record", "");
	T(W_USAGE, 0, p, G, "run", f_scn, "--record", "a.csv", "--record", "b.csv");
	T(W_FAIL, 0, p, G, "run", f_scn, "--record", f_nodir);
	T(W_FAIL, 0, p, G, "run", f_scn); /* valid: no rtloop to play it to */
	verdict("rtctl", f0, i0);
}

/* ---- rigtune ---- */

static void test_rigtune(void **state)
{
	(void)state;
	int f0 = failures, i0 = invocations;
	const int p = RIGTUNE;
	/* the verb's position */
	T(W_USAGE, 0, p, "");
	T(W_USAGE, 0, p, big);
	T(W_USAGE, 0, p, bytes);
	T(W_USAGE, 0, p, esc);
	T(W_USAGE, 0, p, bad_utf8);
	T(W_USAGE, 0, p, "help", big);
	T(W_USAGE, 0, p, "help", esc);
	static const char *const verbs[] = { "summary", "check",   "region", "envelope",
					     "bode",    "nyquist", "margins", "paper" };
	static const bool has_cfg[] = { true, true, true, true, true, true, false, false };
	for (size_t v = 0; v < sizeof verbs / sizeof verbs[0]; v++) {
		const char *vb = verbs[v];
		T(W_USAGE, 0, p, vb, "");
		T(W_USAGE, 0, p, vb, big);
		T(W_USAGE, 0, p, vb, bytes);
		T(W_USAGE, 0, p, vb, esc);
		T(W_USAGE, 0, p, vb, "--bogus");
		T(W_USAGE, 0, p, vb, big_dash);
		T(W_USAGE, 0, p, vb, "-c");
		T(W_USAGE, 0, p, vb, "--json=1");
		if (!has_cfg[v]) {
			T(W_USAGE, 0, p, vb, "-c", f_min);
			continue;
		}
		T(W_USAGE, 0, p, vb, "--set");
		T(W_USAGE, 0, p, vb, "-c", f_fifo);
		T(W_USAGE, 0, p, vb, "-c", f_min, "-c", f_min);
		if (strcmp(vb, "summary") != 0 && strcmp(vb, "check") != 0)
			continue; /* one parser, one loader: the rest through two verbs */
		T(W_USAGE, 0, p, vb, "--set", "");
		T(W_USAGE, 0, p, vb, "--set", big_kv);
		T(W_USAGE, 0, p, vb, "--set", bytes);
		const char *bad_cfg[] = { "", f_missing, f_dir, f_null, f_fifo, f_random, f_bigline,
					  big, big_path, esc };
		for (size_t i = 0; i < sizeof bad_cfg / sizeof bad_cfg[0]; i++) {
			if (!strcmp(vb, "check"))
				T(W_USAGE, 0, p, vb, "-1.56", "-6.06", "-c", bad_cfg[i]);
			else
				T(W_USAGE, 0, p, vb, "-c", bad_cfg[i]);
		}
		T(W_USAGE, F_NOBODY, p, vb, "-c", f_unread);
		T(W_USAGE, 0, p, vb, "--wob", "1", "--wob", "1");
	}
	const char *bad_op[] = { "", "x", "0", "-5", "1e300", "nan", "inf", "50N", big };
	for (size_t i = 0; i < sizeof bad_op / sizeof bad_op[0]; i++) {
		T(W_USAGE, 0, p, "--wob", bad_op[i]);
		T(W_USAGE, 0, p, "--rpm", bad_op[i]);
	}
	/* the verbs valid without arguments (outputs into the test's directory) */
	T0(W_VALID, 0, p);
	T(W_VALID, 0, p, "paper");
	/* check K ZC */
	T(W_USAGE, 0, p, "check");
	T(W_USAGE, 0, p, "check", "1");
	T(W_USAGE, 0, p, "check", "1", "2", "3");
	const char *bad_num[] = { "", "x", "1x", "1e999", "-1e999", "nan", "inf", "--", "1,5",
				  big, bytes };
	for (size_t i = 0; i < sizeof bad_num / sizeof bad_num[0]; i++) {
		T(W_USAGE, 0, p, "check", bad_num[i], "-6.06");
		T(W_USAGE, 0, p, "check", "-1.56", bad_num[i]);
	}
	/* margins --num --den --delay */
	T(W_USAGE, 0, p, "margins");
	T(W_USAGE, 0, p, "margins", "--num", "1");
	T(W_USAGE, 0, p, "margins", "--den", "1 2");
	T(W_USAGE, 0, p, "margins", "--num", "1", "--den");
	const char *bad_poly[] = { "", " ", "x", "1 x", "1;2", "1e999", "nan 1", big, bytes, esc };
	for (size_t i = 0; i < sizeof bad_poly / sizeof bad_poly[0]; i++) {
		T(W_USAGE, 0, p, "margins", "--num", bad_poly[i], "--den", "1 6 11 6");
		T(W_USAGE, 0, p, "margins", "--num", "24", "--den", bad_poly[i]);
	}
	T(W_USAGE, 0, p, "margins", "--num", "0", "--den", "1 6 11 6");
	T(W_USAGE, 0, p, "margins", "--num", "0, 0 0", "--den", "1 6 11 6");
	T(W_USAGE, 0, p, "margins", "--num", "24", "--den", "0 0 0");
	T(W_USAGE, 0, p, "margins", "--num", "1 2 3", "--den", "1 2"); /* improper */
	const char *bad_delay[] = { "", "x", "-1", "-0.1", "1e300", "nan", "inf", "101", big };
	for (size_t i = 0; i < sizeof bad_delay / sizeof bad_delay[0]; i++)
		T(W_USAGE, 0, p, "margins", "--num", "24", "--den", "1 6 11 6", "--delay",
		  bad_delay[i]);
	T(W_USAGE, 0, p, "margins", "--num", "24", "--den", "1 6 11 6", "--delay");
	T(W_USAGE, 0, p, "margins", "--num", "24", "--den", "1 6 11 6", "--num", "2");
	T(W_USAGE, 0, p, "margins", "--num", "24", "--den", "1 6 11 6", "--delay", "1", "--delay",
	  "1");
	/* window and grid options */
	const char *bad_int[] = { "", "x", "2", "1002", "3.5", "99999999999", "1e999", big };
	for (size_t i = 0; i < sizeof bad_int / sizeof bad_int[0]; i++)
		T(W_USAGE, 0, p, "region", "--grid", bad_int[i]);
	const char *bad_range[] = { "", ":", "1", "1:", ":1", "1:1", "2:1", "x:1", "1:x", "1:2:3",
				    "nan:1", big };
	for (size_t i = 0; i < sizeof bad_range / sizeof bad_range[0]; i++) {
		T(W_USAGE, 0, p, "region", "--k-range", bad_range[i]);
		T(W_USAGE, 0, p, "bode", "--w-range", bad_range[i]);
	}
	T(W_USAGE, 0, p, "envelope", "--wob-range", "1:2:0");
	T(W_USAGE, 0, p, "envelope", "--wob-range", "1:2:100000");
	T(W_USAGE, 0, p, "bode", "--w-range", "0:1");
	T(W_USAGE, 0, p, "bode", "--w-range", "-1:1");
	T(W_USAGE, 0, p, "region", "--gm-min", "0.5");
	T(W_USAGE, 0, p, "region", "--rows", "1");
	/* output prefixes: "" refused; missing directories fail (1) */
	T(W_USAGE, 0, p, "nyquist", "-o", "");
	T(W_USAGE, 0, p, "nyquist", "-o", "a", "-o", "b");
	T(W_FAIL, 0, p, "nyquist", "--no-plot", "-o", f_nodir);
	T(W_FAIL, 0, p, "nyquist", "--no-plot", "-o", f_nodir_esc);
	T(W_FAIL, 0, p, "bode", "-o", f_nodir);
	T(W_FAIL, 0, p, "bode", "-o", big_path);
	T(W_FAIL, 0, p, "region", "--grid", "3", "--rows", "2", "-o", f_nodir);
	T(W_FAIL, 0, p, "envelope", "--wob-range", "40:60:2", "--rpm-range", "80:120:2", "-o",
	  f_nodir);
	verdict("rigtune", f0, i0);
}

/* ---- rigfit ---- */

static void test_rigfit(void **state)
{
	(void)state;
	int f0 = failures, i0 = invocations;
	const int p = RIGFIT;
	const char *const verbs[] = { NULL, "severity", "decay" };
	for (size_t v = 0; v < 3; v++) {
		const char *vb = verbs[v];
#define V(want, flags, ...)                                                                        \
	do {                                                                                       \
		if (vb)                                                                            \
			T(want, flags, p, vb, __VA_ARGS__);                                        \
		else                                                                               \
			T(want, flags, p, __VA_ARGS__);                                            \
	} while (0)
		if (vb)
			T(W_USAGE, 0, p, vb);
		else
			T0(W_USAGE, 0, p);
		const char *bad_in[] = { "", f_missing, f_dir, f_null, f_fifo, f_random, f_bigline,
					 big, big_path, bytes, esc, bad_utf8 };
		for (size_t i = 0; i < sizeof bad_in / sizeof bad_in[0]; i++)
			V(W_USAGE, 0, bad_in[i]);
		V(W_USAGE, F_NOBODY, f_unread);
		V(W_USAGE, 0, f_hdr, f_hdr);
		V(W_USAGE, 0, "--bogus", f_hdr);
		V(W_USAGE, 0, big_dash, f_hdr);
		V(W_USAGE, 0, "--json=1", f_hdr);
		V(W_USAGE, 0, f_hdr, "-c");
		V(W_USAGE, 0, f_hdr, "--png");
		V(W_USAGE, 0, f_hdr, "--map");
		const char *bad_map[] = { "", "=", "a=b", "omega2_rpm=", "=x", big, bytes, esc };
		for (size_t i = 0; i < sizeof bad_map / sizeof bad_map[0]; i++)
			V(W_USAGE, 0, f_hdr, "--map", bad_map[i]);
		V(W_USAGE, 0, f_hdr, "--set", "x");
		V(W_USAGE, 0, f_hdr, "-c", f_min, "--set", big);
		V(W_USAGE, 0, f_hdr, "-c", f_min, "-c", f_min);
		V(W_USAGE, 0, f_hdr, "--png", "a.png", "--png", "b.png");
		const char *bad_cfg[] = { "", f_missing, f_dir, f_null, f_fifo, f_random, f_bigline,
					  big };
		for (size_t i = 0; i < sizeof bad_cfg / sizeof bad_cfg[0]; i++)
			V(W_USAGE, 0, f_hdr, "-c", bad_cfg[i]);
		V(W_USAGE, F_NOBODY, f_hdr, "-c", f_unread);
#undef V
	}
	/* a table without rows: no usable data (1) */
	T(W_FAIL, 0, p, f_hdr);
	/* numbers */
	const char *bad_num[] = { "", "x", "-1", "1e999", "nan", "1x", big };
	for (size_t i = 0; i < sizeof bad_num / sizeof bad_num[0]; i++) {
		T(W_USAGE, 0, p, f_plateaus, "--rpm0", bad_num[i]);
		T(W_USAGE, 0, p, f_plateaus, "--min-wob", bad_num[i]);
		T(W_USAGE, 0, p, "severity", f_hdr, "--window", bad_num[i]);
		T(W_USAGE, 0, p, "decay", f_hdr, "--settle", bad_num[i]);
	}
	T(W_USAGE, 0, p, "--recording", f_plateaus, "--speed-tol", "2");
	T(W_USAGE, 0, p, "severity", f_hdr, "--window", "0");
	const char *bad_word[] = { "", "x", "OMEGA2", big, bytes, esc };
	for (size_t i = 0; i < sizeof bad_word / sizeof bad_word[0]; i++) {
		T(W_USAGE, 0, p, "decay", f_hdr, "--signal", bad_word[i]);
		T(W_USAGE, 0, p, "decay", f_hdr, "--given", bad_word[i]);
	}
	/* the residual plot into a missing directory: the report stands, exit 1 */
	T(W_FAIL, 0, p, f_plateaus, "--png", f_nodir);
	T(W_FAIL, 0, p, f_plateaus, "--png", f_nodir_esc);
	verdict("rigfit", f0, i0);
}

/* The checks themselves can fail: a program that exits 0, says nothing,
 * echoes, prints an escape sequence or hangs is caught (run through sh,
 * which stands in for a broken program). */
static void test_checks_can_fail(void **state)
{
	(void)state;
	/* borrow slot RIGFIT for /bin/sh, named "rigfit" so the prefix check passes */
	char saved[PATH_MAX];
	strcpy(saved, bin[RIGFIT]);
	strcpy(bin[RIGFIT], "/bin/sh");
	int f0 = failures;
	check(__LINE__, W_USAGE, 0, RIGFIT, (const char *const[]){ "-c", "exit 0", NULL });
	check(__LINE__, W_USAGE, 0, RIGFIT, (const char *const[]){ "-c", "exit 2", NULL });
	check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo \"rigfit: $1\" >&2; exit 2", "x", big, NULL });
	check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "printf 'rigfit: \\033[31m\\n' >&2; exit 2", NULL });
	check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo 'sh: x' >&2; exit 2", NULL });
	check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo 'rigfit: x' >&2; kill -SEGV $$", NULL });
	check(__LINE__, W_USAGE, 0, RIGFIT,
	      (const char *const[]){ "-c", "echo 'rigfit: x' >&2; sleep 30 & exit 2", NULL });
	int caught = failures - f0;
	failures = f0;
	strcpy(bin[RIGFIT], saved);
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
		cmocka_unit_test(test_rtctl),		cmocka_unit_test(test_rigtune),
		cmocka_unit_test(test_rigfit),
	};
	int rc = cmocka_run_group_tests(tests, setup, teardown);
	print_message("test_cli_abuse: %d invocations in all\n", invocations);
	return rc;
}
