/*
 * rigtune_exec.c - running the rigtune program from a test (rigtune_exec.h).
 */
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/rigtune/rigtune_exec.h"
#include "tests/testutil.h"

static void slurp(const char *path, char *buf, size_t cap)
{
	FILE *f = fopen(path, "r");
	assert_non_null(f);
	const size_t n = fread(buf, 1, cap - 1, f);
	buf[n] = '\0';
	assert_int_equal(ferror(f), 0);
	fclose(f);
	unlink(path);
}

int rx_run(const char *bin, const char *dir, const char *gnuplot, const char *const *args,
	   char *out, char *err, size_t cap)
{
	char po[256], pe[256];
	snprintf(po, sizeof po, "%s/stdout", dir);
	snprintf(pe, sizeof pe, "%s/stderr", dir);
	char *argv[32];
	int n = 0;
	argv[n++] = (char *)(uintptr_t)bin;
	for (; args[n - 1] && n < 31; n++)
		argv[n] = (char *)(uintptr_t)args[n - 1];
	assert_null(args[n - 1]); /* every argument passed */
	argv[n] = NULL;
	fflush(NULL);
	const pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		const int fo = open(po, O_WRONLY | O_CREAT | O_TRUNC, 0600);
		const int fe = open(pe, O_WRONLY | O_CREAT | O_TRUNC, 0600);
		if (fo < 0 || fe < 0 || dup2(fo, 1) < 0 || dup2(fe, 2) < 0 ||
		    (gnuplot && setenv("RIGTUNE_GNUPLOT", gnuplot, 1) < 0))
			_exit(99);
		execv(argv[0], argv);
		_exit(98);
	}
	const int st = tu_wait_child(pid, 120000);
	assert_true(st >= 0 && WIFEXITED(st));
	slurp(po, out, cap);
	slurp(pe, err, cap);
	return WEXITSTATUS(st);
}
