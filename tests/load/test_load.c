/*
 * test_load.c - a short `make load` (tests/load/load.sh for 30 s): the
 * whole emulated rig with rtloop at a 10 kHz control period and a recorder
 * attached; no record lost by the recorder, no trip, no process dead, none
 * that exits other than 0 on SIGTERM, the loop doing its work (rows for
 * 90% of the periods), and no VmRSS growth beyond 1 MiB after a 10 s
 * warm-up (the 64 Ki-slot rings take 6.6 s to fill). Overruns are printed,
 * not judged. Under the sanitizers the memory is reported, not judged
 * (their shadow memory and quarantine grow with any allocation), and the
 * control period is 1 ms: ASan triples the recorder's cost per record, and
 * at 10 kHz a recorder under it lapped the 1 kHz device rings in CI (6000
 * records lost per channel); the 10 kHz figure is the plain build's, the
 * SAN run is for the memory errors of the same code paths.
 *
 * Needs SCHED_FIFO (root, or an RLIMIT_RTPRIO of 20): the recorder runs at
 * priority 10, the I/O drivers at 20 (load.sh says why); skipped without.
 * It holds about 1.4 of this VM's 2 cores for its 45 s (rtloop and stepperd
 * at 10 kHz, the recorder): robust against other work at normal priority
 * (passed at load averages of 6 to 16, also under SAN=1), not against
 * another rig's real-time threads on the same cores at the same time.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmocka.h>

#include "tests/testutil.h"

#if defined(__SANITIZE_ADDRESS__)
#define RSS_SLACK "off"
#define PERIOD_S "0.001"
#else
#define RSS_SLACK "1024"
#define PERIOD_S "0.0001"
#endif

static void test_short_load(void **state)
{
	(void)state;
	struct rlimit rl;
	if (geteuid() != 0 && (getrlimit(RLIMIT_RTPRIO, &rl) < 0 || rl.rlim_cur < 20)) {
		print_message("skipped: needs SCHED_FIFO (root or RLIMIT_RTPRIO >= 20) for the "
			      "recorder and the drivers\n");
		skip();
	}
	char dir[128], cmd[512];
	snprintf(dir, sizeof dir, "/tmp/rtrig-load.%d", (int)getpid());
	snprintf(cmd, sizeof cmd,
		 "LOAD_SECONDS=30 LOAD_PHASE_S=15 LOAD_RSS_SLACK_KIB=%s LOAD_PERIOD_S=%s bash "
		 "tests/load/load.sh %s %s 2>&1",
		 RSS_SLACK, PERIOD_S, LOAD_BIN, dir);
	int st;
	char *out = tu_run(cmd, &st);
	fputs(out, stdout); /* the report (print_message would cut it) */
	fflush(stdout);
	if (st != 0)
		print_error("the logs are in %s\n", dir);
	const bool pass = strstr(out, "load: PASS") && strstr(out, "(lost 0) ctl=");
	free(out);
	assert_int_equal(st, 0);
	assert_true(pass);
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	out = tu_run(cmd, &st);
	free(out);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_short_load),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
