/*
 * test_rtctl_cli.c - rtctl's command line without a rig (the program run
 * as the operator runs it; rtloop's socket a path where nothing listens):
 *  - every verb's options as README's rtctl table gives them (and the
 *    global ones) appear, each and no other, in the verb's usage line, in
 *    its option list and in its entry of `rtctl --help`; the parser takes
 *    each one (its complaint, if any, is about the value or the rig, never
 *    an unknown option) and refuses one not listed;
 *  - with rtloop down, the message says rtloop is not running and names
 *    the installed unit of the configuration used
 *    (rtrig-rtloop@NAME.service for NAME.ini, config/systemd/) and the
 *    target that starts the rig; a socket file nobody listens on is said
 *    to be left from a run that ended;
 *  - `status --watch` on a terminal (a pty) redraws in place: each refresh
 *    homes the cursor and clears the screen before its block (off a
 *    terminal, plain successive blocks: test_rtctl).
 */
#include <errno.h>
#include <poll.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "tests/rtctl/rtctl_testlib.h"
#include "tests/testutil.h"

#define NOSOCK "/nonexistent-rtctl-test/rtloop.sock"
#define NOFILE "/nonexistent-rtctl-test/x"

struct verb_opts {
	const char *verb;     /* NULL: the global options */
	const char *operand;  /* one operand the parser needs before, or NULL */
	const char *opts[4];  /* as in README: a value after each with '=' cut off */
	bool takes_value[4];
};

/* README "rtctl: the operator's tool": the usage line and the verb table. */
static const struct verb_opts table[] = {
	{ NULL, NULL, { "-c", "--instance", "--socket" }, { true, true, true } },
	{ "status", NULL, { "--watch", "--count", "--json" }, { true, true, false } },
	{ "mode", NULL, { NULL }, { false } },
	{ "set", NULL, { NULL }, { false } },
	{ "get", NULL, { NULL }, { false } },
	{ "estop", NULL, { NULL }, { false } },
	{ "reset", NULL, { NULL }, { false } },
	{ "tare", NULL, { "--force" }, { false } },
	{ "latency", NULL, { NULL }, { false } },
	{ "record", NOFILE ".csv", { "--duration", "--channels", "--priority" }, { true, true, true } },
	{ "sweep", NULL, { "--out", "--timeout", "--record" }, { true, true, true } },
	{ "run", NOFILE ".scn", { "--record", "--idle-at-end" }, { true, false } },
};

/* Runs "rtctl <args>" (stderr merged); the output, status in *st. */
#define rtctl(st, ...) rtt_run(RTCTL_BIN, (st), __VA_ARGS__)

/* How many times "[-" opens an option in text[0..len). */
static int options_in(const char *text, size_t len)
{
	int n = 0;
	for (const char *p = text; (p = strstr(p, "[-")) && p < text + len; p++)
		n++;
	return n;
}

static int nopts(const struct verb_opts *v)
{
	int n = 0;
	while (n < 4 && v->opts[n])
		n++;
	return n;
}

/* "[OPT" inside text[0..len). */
static bool names(const char *text, size_t len, const char *opt)
{
	char want[40];
	snprintf(want, sizeof want, "[%s", opt);
	const char *p = strstr(text, want);
	return p && p < text + len;
}

static void test_help_and_parser_agree(void **state)
{
	(void)state;
	int st;
	char *overview = rtctl(&st, "--help");
	assert_int_equal(st, 0);
	const char *verbs = strstr(overview, "\nverbs:\n");
	assert_non_null(verbs);
	for (size_t i = 0; i < sizeof table / sizeof table[0]; i++) {
		const struct verb_opts *v = &table[i];
		int n = nopts(v);
		char *help = v->verb ? rtctl(&st, "%s --help", v->verb) : strdup(overview);
		assert_int_equal(st, 0);
		/* the usage line: up to the first blank line */
		assert_int_equal(strncmp(help, "usage: rtctl", 12), 0);
		size_t usage_len = (size_t)(strstr(help, "\n\n") - help);
		assert_int_equal(options_in(help, usage_len), n);
		/* the verb's entry in the overview: to the next line that begins
		 * another verb ("  x" at column 2) */
		const char *entry = overview, *entry_end = overview + usage_len;
		if (v->verb) {
			char head[40];
			snprintf(head, sizeof head, "\n  %s ", v->verb);
			entry = strstr(verbs, head);
			assert_non_null(entry);
			entry_end = entry + 1;
			while (*entry_end && !(entry_end[0] == '\n' && entry_end[1] != ' ') &&
			       !(!strncmp(entry_end, "\n  ", 3) && entry_end[3] != ' '))
				entry_end++;
			assert_int_equal(options_in(entry, (size_t)(entry_end - entry)), n);
		}
		for (int k = 0; k < n; k++) {
			const char *opt = v->opts[k];
			print_message("%s %s\n", v->verb ? v->verb : "(global)", opt);
			assert_true(names(help, usage_len, opt));
			assert_true(names(entry, (size_t)(entry_end - entry), opt));
			/* listed with its description: "  OPT" or "  -c, --config" */
			char listed[40];
			snprintf(listed, sizeof listed, "\n  %s", opt);
			assert_non_null(strstr(help + usage_len, listed));
			/* the parser takes it */
			char *out;
			const char *val = v->takes_value[k] ? " " NOFILE : "";
			if (v->verb)
				out = rtctl(&st, "--socket " NOSOCK " %s %s %s%s", v->verb,
					    v->operand ? v->operand : "", opt, val);
			else
				out = rtctl(&st, "%s%s --socket " NOSOCK " estop", opt, val);
			assert_null(strstr(out, "unknown option"));
			assert_null(strstr(out, "unexpected argument"));
			assert_true(st == 1 || st == 2);
			free(out);
		}
		/* and refuses another (mode, set, get ... take no option: their
		 * operands are theirs to judge) */
		if (n) {
			char *out = v->verb ? rtctl(&st, "--socket " NOSOCK " %s %s --bogus", v->verb,
						    v->operand ? v->operand : "")
					    : rtctl(&st, "--bogus --socket " NOSOCK " estop");
			assert_int_equal(st, 2);
			assert_non_null(strstr(out, "unknown option \"--bogus\""));
			free(out);
		}
		free(help);
	}
	free(overview);
}

static void test_rtloop_down_names_the_unit(void **state)
{
	(void)state;
	int st;
	char *out = rtctl(&st, "-c config/sim.ini --socket " NOSOCK " estop");
	assert_int_equal(st, 1);
	assert_non_null(strstr(out, "rtctl: rtloop is not running"));
	assert_non_null(strstr(out, "no socket " NOSOCK));
	assert_non_null(strstr(out, "systemctl status rtrig-rtloop@sim.service"));
	assert_non_null(strstr(out, "systemctl start rtrig-sim.target"));
	assert_null(strstr(out, "status rtloop)"));
	assert_null(strchr(strchr(out, '\n') + 1, '\n')); /* one line */
	free(out);
	out = rtctl(&st, "-c config/rig.ini --socket " NOSOCK " mode idle");
	assert_int_equal(st, 1);
	assert_non_null(strstr(out, "systemctl status rtrig-rtloop@rig.service"));
	assert_non_null(strstr(out, "systemctl start rtrig.target"));
	free(out);
	/* a socket file left behind: nobody listens (connection refused) */
	struct sockaddr_un a = { .sun_family = AF_UNIX };
	snprintf(a.sun_path, sizeof a.sun_path, "/tmp/test_rtctl_cli.%d.sock", (int)getpid());
	unlink(a.sun_path);
	int fd = socket(AF_UNIX, SOCK_STREAM, 0);
	assert_true(fd >= 0);
	assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof a), 0);
	assert_int_equal(close(fd), 0);
	out = rtctl(&st, "-c config/sim.ini --socket %s reset", a.sun_path);
	unlink(a.sun_path);
	assert_int_equal(st, 1);
	assert_non_null(strstr(out, "rtctl: rtloop is not running: its socket"));
	assert_non_null(strstr(out, "left from a run that ended (connection refused)"));
	assert_non_null(strstr(out, "systemctl status rtrig-rtloop@sim.service"));
	free(out);
}

static int count_of(const char *text, const char *what)
{
	int n = 0;
	for (const char *p = text; (p = strstr(p, what)); p += strlen(what))
		n++;
	return n;
}

static void test_status_watch_redraws_on_a_terminal(void **state)
{
	(void)state;
	int master;
	pid_t pid = forkpty(&master, NULL, NULL, NULL);
	assert_true(pid >= 0);
	if (pid == 0) {
		execl(RTCTL_BIN, "rtctl", "-c", "config/sim.ini", "--instance", "tnoneXwatch",
		      "--socket", NOSOCK, "status", "--watch", "0.1", "--count", "3", (char *)NULL);
		_exit(127);
	}
	static char out[1 << 16];
	size_t n = 0;
	int64_t end = tu_mono_ns() / 1000000 + 10000;
	for (;;) {
		struct pollfd p = { .fd = master, .events = POLLIN };
		int rc = poll(&p, 1, 200);
		if (rc > 0) {
			ssize_t k = read(master, out + n, sizeof out - 1 - n);
			if (k <= 0)
				break; /* EIO: the child closed the terminal */
			n += (size_t)k;
		}
		assert_true(tu_mono_ns() / 1000000 < end);
	}
	out[n] = '\0';
	close(master);
	int st = tu_wait_child(pid, 5000);
	assert_true(WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 0);
	int clears = count_of(out, "\033[H\033[2J"), blocks = count_of(out, "rtrig status:");
	print_message("on a pty: %d blocks, %d redraws (%zu bytes)\n", blocks, clears, n);
	assert_int_equal(blocks, 3);
	assert_int_equal(clears, 3);
	/* each block follows its clear */
	assert_true(strstr(out, "\033[H\033[2J") < strstr(out, "rtrig status:"));
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_help_and_parser_agree),
		cmocka_unit_test(test_rtloop_down_names_the_unit),
		cmocka_unit_test(test_status_watch_redraws_on_a_terminal),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
