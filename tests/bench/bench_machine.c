/*
 * bench_machine.c - the machine facts the benchmarks print beside their
 * figures: CPU model (and whether it is virtual), a sysfs/procfs line, the
 * cost of one clock read. Invariant: a fact that cannot be read is printed
 * as "unknown (<reason>)", never guessed.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "tests/bench/bench_machine.h"
#include "tests/bench/bench_util.h"


/* First line of path, without its newline, or "unknown (<reason>)". */
void bench_read_line(const char *path, char *out, size_t len)
{
	FILE *f = fopen(path, "r");
	if (!f) {
		snprintf(out, len, "unknown (%s: %s)", path, strerror(errno));
		return;
	}
	if (!fgets(out, (int)len, f))
		snprintf(out, len, "unknown (%s is empty)", path);
	out[strcspn(out, "\n")] = '\0';
	if (fclose(f) != 0)
		snprintf(out, len, "unknown (%s: %s)", path, strerror(errno));
}

/* CPU model ("model name") and whether the "hypervisor" flag is set. */
void bench_cpu_model(char *out, size_t len, int *virt)
{
	snprintf(out, len, "unknown (no \"model name\" in /proc/cpuinfo)");
	*virt = 0;
	FILE *f = fopen("/proc/cpuinfo", "r");
	if (!f) {
		snprintf(out, len, "unknown (/proc/cpuinfo: %s)", strerror(errno));
		return;
	}
	char line[4096];
	int have_model = 0, have_flags = 0;
	while ((!have_model || !have_flags) && fgets(line, sizeof line, f)) {
		char *colon = strchr(line, ':');
		if (!colon)
			continue;
		if (!have_model && strncmp(line, "model name", 10) == 0) {
			const char *v = colon + 1 + (colon[1] == ' ');
			snprintf(out, len, "%.*s", (int)strcspn(v, "\n"), v);
			have_model = 1;
		} else if (!have_flags && strncmp(line, "flags", 5) == 0) {
			*virt = strstr(colon, " hypervisor") != NULL;
			have_flags = 1;
		}
	}
	fclose(f); /* read-only: nothing to lose */
}

/* Cost of one bus_now_ns() (clock_gettime(CLOCK_MONOTONIC)), ns. */
double bench_clock_cost_ns(void)
{
	const int n = 1000000;
	int64_t t0 = bus_now_ns(), sink = 0;
	for (int i = 0; i < n; i++)
		sink += bus_now_ns();
	int64_t t1 = bus_now_ns();
	return sink == 42 ? 0.0 : (double)(t1 - t0) / n;
}

