/*
 * cli_abuse.c - the harness of the test_cli_abuse programs (see
 * cli_abuse.h): running one invocation (own process group, stdin
 * /dev/null, output in memfds, killed after TIMEOUT_MS, optionally as
 * nobody), /dev/shm compared before and after, the checks of its output and
 * status, and the fixtures.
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


#include "tests/cli/cli_abuse.h"

#if !defined(RIGSIM_BIN) || !defined(RTLOOP_BIN) || !defined(XBEED_BIN) ||                       \
	!defined(STEPPERD_BIN) || !defined(SERVOD_BIN) || !defined(LOADCELLD_BIN) ||             \
	!defined(RTCTL_BIN) || !defined(RIGTUNE_BIN) || !defined(RIGFIT_BIN) || !defined(CANHUB_BIN)
#error "tests/cli/cli_tests.mk passes every program's path (RIGSIM_BIN ... CANHUB_BIN)"
#endif

struct cli_fx cx = {
	.esc = "\x1b[31mred\x1b[0m\x1b]0;title\x07\x1b[2J",
	.bad_utf8 = "\xc3\x28\xa0\xa1\xe2\x28\xa1\xf0\x28\x8c\xbc\xfe\xff\xc0\xaf",
	.f_null = "/dev/null",
};
const char *const cli_names[NPROGS] = { "rigsim", "rtloop", "xbeed", "stepperd", "servod",
					"loadcelld", "rtctl", "rigtune", "rigfit", "canhub" };
const char *const cli_paths[NPROGS] = { RIGSIM_BIN, RTLOOP_BIN, XBEED_BIN, STEPPERD_BIN,
					SERVOD_BIN, LOADCELLD_BIN, RTCTL_BIN, RIGTUNE_BIN,
					RIGFIT_BIN, CANHUB_BIN };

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
	memcpy(&argv[0], &cli_names[prog], sizeof argv[0]); /* execv takes char *const[] */
	memcpy(&argv[1], args, n * sizeof argv[0]);
	pid_t parent = getpid(), pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		setpgid(0, 0);
		int in = open("/dev/null", O_RDONLY);
		if (in < 0 || dup2(in, 0) < 0 || dup2(fo, 1) < 0 || dup2(fe, 2) < 0 || chdir(cx.dir) < 0)
			_exit(126);
		if ((flags & F_NOBODY) && geteuid() == 0 &&
		    (setgroups(0, NULL) < 0 || setgid(65534) < 0 || setuid(65534) < 0))
			_exit(126);
		tu_die_with_parent(parent); /* after setuid, which clears it */
		/* SAN=1: LeakSanitizer's scan at exit triples a start-up; every
		 * 8th invocation keeps it (unless ASAN_OPTIONS says otherwise) */
		if (!getenv("ASAN_OPTIONS") && cx.invocations % 8 != 0)
			setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
		execv(cx.bin[prog], argv);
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
	snprintf(pre, sizeof pre, "%s.", cx.inst);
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
	size_t o = (size_t)snprintf(b, n, "%s", cli_names[prog]);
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

void cli_check(int line, enum want want, unsigned flags, int prog, const char *const *args)
{
	struct shm_set before, after;
	shm_list(&before);
	struct result r;
	run(prog, flags, args, &r);
	cx.invocations++;
	shm_list(&after);

	char why[512] = "";
	size_t w = 0;
#define WHY(...) (w += (size_t)snprintf(why + w, w < sizeof why ? sizeof why - w : 0, __VA_ARGS__))
	const size_t nl = strlen(cli_names[prog]);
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
	    (strncmp(r.err, cli_names[prog], nl) != 0 || (r.err[nl] != ':' && r.err[nl] != ' ')))
		WHY("stderr does not start with \"%s:\"; ", cli_names[prog]);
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
		cx.failures++;
	}
	free(r.out);
	free(r.err);
}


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
	assert_true((size_t)snprintf(dst, PATH_MAX, "%s/%s", cx.dir, name) < PATH_MAX);
}

int cli_setup(void **state)
{
	(void)state;
	for (int i = 0; i < NPROGS; i++)
		assert_non_null(realpath(cli_paths[i], cx.bin[i]));
	cx.inst = tu_instance("abuse");
	snprintf(cx.set_inst, sizeof cx.set_inst, "bus.instance=%s", cx.inst);
	snprintf(cx.dir, sizeof cx.dir, "/tmp/rtrig-abuse-%d-XXXXXX", (int)getpid());
	assert_non_null(mkdtemp(cx.dir));
	assert_int_equal(chmod(cx.dir, 0755), 0); /* nobody may look in (F_NOBODY) */
	path_in(cx.nosock, "no.sock");
	cx.big = repeat("", 'A', BIG_ARG);
	cx.big_dash = repeat("--", 'A', BIG_ARG);
	cx.big_set = repeat("bus.instance=", 'A', BIG_ARG);
	cx.big_kv = repeat("control.wob_setpoint_n=", '1', BIG_ARG);
	cx.big_path = repeat("/tmp/", 'A', BIG_ARG);
	for (int i = 1; i < 256; i++)
		cx.bytes[i - 1] = (char)i;
	cx.bytes[255] = '\0';

	path_in(cx.f_missing, "missing.ini");
	path_in(cx.f_dir, "adir");
	assert_int_equal(mkdir(cx.f_dir, 0755), 0);
	path_in(cx.f_fifo, "fifo");
	assert_int_equal(mkfifo(cx.f_fifo, 0644), 0);
	path_in(cx.f_unread, "unreadable");
	write_file(cx.f_unread, "[bus]\n", 6);
	assert_int_equal(chmod(cx.f_unread, 0), 0);
	/* 1 MiB on one line, and 1 MiB of random bytes (NULs included) */
	char *line = repeat("[bus]\ninstance=", 'A', BIG_FILE);
	path_in(cx.f_bigline, "bigline");
	write_file(cx.f_bigline, line, BIG_FILE);
	free(line);
	unsigned char *rnd = malloc(BIG_FILE);
	assert_non_null(rnd);
	uint64_t x = 0x9e3779b97f4a7c15u;
	for (size_t i = 0; i < BIG_FILE; i++) {
		x ^= x << 13, x ^= x >> 7, x ^= x << 17;
		rnd[i] = (unsigned char)x;
	}
	path_in(cx.f_random, "random");
	write_file(cx.f_random, rnd, BIG_FILE);
	free(rnd);
	/* a valid minimal configuration on the private instance, a valid
	 * scenario, a header without rows, a valid plateau table */
	char ini[128];
	int n = snprintf(ini, sizeof ini, "[bus]\ninstance = %s\n", cx.inst);
	path_in(cx.f_min, "min.ini");
	write_file(cx.f_min, ini, (size_t)n);
	static const char scn[] = "0 mode idle\n0.1 end\n";
	path_in(cx.f_scn, "ok.scn");
	write_file(cx.f_scn, scn, sizeof scn - 1);
	static const char hdr[] = "wob_n,omega2_rad_s,tob_nm\n";
	path_in(cx.f_hdr, "header.csv");
	write_file(cx.f_hdr, hdr, sizeof hdr - 1);
	char tab[4096];
	size_t o = (size_t)snprintf(tab, sizeof tab, "wob_n,omega2_rad_s,tob_nm,tob_std_nm\n");
	for (int i = 0; i < 4; i++)
		for (int k = 0; k < 4; k++) {
			double f = 20.0 + 20 * i, w = 4.0 + 8 * k, rpm = w * 60 / (2 * M_PI);
			double tob = 0.07 * pow(f, 0.6) * pow(rpm, -0.49) * (1 - exp(-rpm / 5)) *
				     (1 + 0.001 * ((i * 7 + k * 3) % 5 - 2));
			o += (size_t)snprintf(tab + o, sizeof tab - o, "%g,%g,%.9g,0.0001\n", f, w, tob);
		}
	path_in(cx.f_plateaus, "plateaus.csv");
	write_file(cx.f_plateaus, tab, o);
	snprintf(cx.f_nodir, sizeof cx.f_nodir, "%s/no/such/dir/out.csv", cx.dir);
	snprintf(cx.f_nodir_esc, sizeof cx.f_nodir_esc, "%s/no\x1b[31m\xff/out.csv", cx.dir);
	return 0;
}

int cli_teardown(void **state)
{
	(void)state;
	char cmd[PATH_MAX + 16];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", cx.dir);
	int st;
	free(tu_run(cmd, &st));
	free(cx.big);
	free(cx.big_dash);
	free(cx.big_set);
	free(cx.big_kv);
	free(cx.big_path);
	return 0;
}

void cli_verdict(const char *what, int before_failures, int before_inv)
{
	print_message("%s: %d invocations, %d failed\n", what, cx.invocations - before_inv,
		      cx.failures - before_failures);
	assert_int_equal(cx.failures - before_failures, 0);
}
