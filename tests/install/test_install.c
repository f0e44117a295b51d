/*
 * test_install.c - `make install` and the systemd units:
 *   - into a temporary DESTDIR with PREFIX=/usr: the programs, both rig
 *     configurations (with the group keys set to rtrig, and still valid for
 *     every program's schemas), the scenarios, the units (their paths
 *     replaced: every ExecStart names an installed program and an installed
 *     configuration), tmpfiles.d and sysusers.d, the README;
 *   - into a temporary PREFIX (so that the units' programs exist):
 *     `systemd-analyze verify` of every unit, the templates as the
 *     instances the targets start (@sim, @rig), with no complaint at all.
 * Run from the top of the tree (it runs make).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "tests/testutil.h"

static const char *const programs[] = { "rigsim", "rtloop", "xbeed", "stepperd", "servod",
					"loadcelld", "rigtune", "rigfit", "canhub" };
static const char *const units[] = { "rtrig-rigsim@", "rtrig-xbeed@", "rtrig-stepperd@",
				     "rtrig-servod@", "rtrig-loadcelld@", "rtrig-rtloop@" };

static char *slurp(const char *path)
{
	FILE *f = fopen(path, "r");
	if (!f)
		fail_msg("%s: not installed", path);
	static char buf[1 << 20];
	size_t n = fread(buf, 1, sizeof buf - 1, f);
	buf[n] = 0;
	fclose(f);
	return buf;
}

static void expect_mode(const char *path, mode_t mode)
{
	struct stat st;
	if (stat(path, &st) < 0)
		fail_msg("%s: not installed", path);
	if ((st.st_mode & 0777) != mode)
		fail_msg("%s: mode %o, expected %o", path, st.st_mode & 0777, mode);
}

static void test_install_tree(void **state)
{
	(void)state;
	char dest[128], cmd[700], p[512];
	snprintf(dest, sizeof dest, "/tmp/rtrig-install.%d", (int)getpid());
	snprintf(cmd, sizeof cmd, "make -s --no-print-directory install DESTDIR=%s PREFIX=/usr 2>&1",
		 dest);
	int st;
	char *out = tu_run(cmd, &st);
	if (st != 0)
		fail_msg("make install failed (%d): %s", st, out);
	free(out);
	for (size_t i = 0; i < sizeof programs / sizeof programs[0]; i++) {
		snprintf(p, sizeof p, "%s/usr/bin/%s", dest, programs[i]);
		expect_mode(p, 0755);
	}
	const char *ini[] = { "sim.ini", "rig.ini" };
	for (int i = 0; i < 2; i++) {
		snprintf(p, sizeof p, "%s/etc/rtrig/%s", dest, ini[i]);
		expect_mode(p, 0644);
		const char *s = slurp(p);
		assert_non_null(strstr(s, "\nsocket_group = rtrig\n"));
		assert_non_null(strstr(s, "\ngroup = rtrig\n"));
		/* every program's schemas accept it (rigsim resolves no group here) */
		snprintf(cmd, sizeof cmd, "build/bin/rigsim --dump-config -c %s > /dev/null 2>&1", p);
		char *o = tu_run(cmd, &st);
		free(o);
		if (st != 0)
			fail_msg("%s: refused by rigsim --dump-config (status %d)", p, st);
	}
	snprintf(p, sizeof p, "%s/usr/share/rtrig/scenarios/stickslip.scn", dest);
	expect_mode(p, 0644);
	snprintf(p, sizeof p, "%s/usr/lib/tmpfiles.d/rtrig.conf", dest);
	assert_non_null(strstr(slurp(p), "/run/rtrig"));
	snprintf(p, sizeof p, "%s/usr/lib/sysusers.d/rtrig.conf", dest);
	assert_non_null(strstr(slurp(p), "u rtrig"));
	snprintf(p, sizeof p, "%s/usr/share/doc/rtrig/README.md", dest);
	expect_mode(p, 0644);
	for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
		snprintf(p, sizeof p, "%s/usr/lib/systemd/system/%s.service", dest, units[i]);
		const char *s = slurp(p);
		assert_null(strstr(s, "@BINDIR@"));
		assert_null(strstr(s, "@SYSCONFDIR@"));
		const char *e = strstr(s, "\nExecStart=/usr/bin/");
		assert_non_null(e);
		char prog[64];
		assert_int_equal(sscanf(e + strlen("\nExecStart=/usr/bin/"), "%63s", prog), 1);
		snprintf(p, sizeof p, "%s/usr/bin/%s", dest, prog);
		expect_mode(p, 0755);
		assert_non_null(strstr(s, " -c /etc/rtrig/%i.ini"));
		assert_non_null(strstr(s, "Type=notify"));
		assert_non_null(strstr(s, "WatchdogSec="));
	}
	const char *targets[] = { "rtrig.target", "rtrig-sim.target" };
	for (int i = 0; i < 2; i++) {
		snprintf(p, sizeof p, "%s/usr/lib/systemd/system/%s", dest, targets[i]);
		assert_non_null(strstr(slurp(p), "rtrig-rtloop@"));
	}
	snprintf(cmd, sizeof cmd, "rm -rf %s", dest);
	out = tu_run(cmd, &st);
	free(out);
}

static void test_units_verify(void **state)
{
	(void)state;
	int st;
	char *out = tu_run("command -v systemd-analyze", &st);
	free(out);
	if (st != 0) {
		print_message("skipped: systemd-analyze is not installed (Debian package systemd; "
			      "make deps installs it)\n");
		skip();
	}
	char prefix[128], cmd[2048];
	snprintf(prefix, sizeof prefix, "/tmp/rtrig-prefix.%d", (int)getpid());
	snprintf(cmd, sizeof cmd, "make -s --no-print-directory install PREFIX=%s 2>&1", prefix);
	out = tu_run(cmd, &st);
	if (st != 0)
		fail_msg("make install failed (%d): %s", st, out);
	free(out);
	size_t n = (size_t)snprintf(cmd, sizeof cmd,
				    "cd %s/lib/systemd/system && SYSTEMD_UNIT_PATH=%s/lib/systemd/system: "
				    "systemd-analyze verify rtrig.target rtrig-sim.target",
				    prefix, prefix);
	const char *inst[] = { "sim", "rig" };
	for (int k = 0; k < 2; k++)
		for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
			if (k == 0 || strcmp(units[i], "rtrig-rigsim@"))
				n += (size_t)snprintf(cmd + n, sizeof cmd - n, " %s%s.service", units[i],
						      inst[k]);
	snprintf(cmd + n, sizeof cmd - n, " 2>&1");
	out = tu_run(cmd, &st);
	print_message("systemd-analyze verify: status %d%s%s", st, out[0] ? ":\n" : "\n", out);
	assert_int_equal(st, 0);
	assert_string_equal(out, "");
	free(out);
	snprintf(cmd, sizeof cmd, "rm -rf %s", prefix);
	out = tu_run(cmd, &st);
	free(out);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_install_tree),
		cmocka_unit_test(test_units_verify),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
