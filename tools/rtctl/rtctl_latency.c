/*
 * rtctl_latency.c - `rtctl latency`: rtloop's `latency bins` reply (README
 * "Control socket") shown as its summary and a histogram table.
 *
 * The reply's bins are rtloop's 1 us histogram bins ("index:count", plus
 * "over:count" beyond the last); the table pools them into 1-2-5 decades of
 * microseconds so that a microsecond-scale loop and a millisecond-scale
 * outlier show on one screen. Invariant: the table's rows add up to the
 * reply's cycle count (checked: a mismatch is reported, never hidden).
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/rtctl/rtctl.h"
#include "tools/rtctl/rtctl_help.h"
#include "tools/rtctl/rtctl_sock.h"

static const long edges_us[] = { 0, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000 };
#define NEDGES (sizeof edges_us / sizeof edges_us[0])

/* The value of "key=" in the reply, or NULL. */
static const char *field(const char *reply, const char *key)
{
	size_t k = strlen(key);
	for (const char *p = reply; (p = strstr(p, key)); p += k)
		if ((p == reply || p[-1] == ' ') && p[k] == '=')
			return p + k + 1;
	return NULL;
}

int rtctl_latency(const struct rtctl *x, int argc, char **argv)
{
	(void)argv;
	if (argc != 1)
		return rtctl_usage_error("latency", "takes no arguments");
	static char reply[RTCTL_REPLY_MAX];
	enum rtctl_reply r = rtctl_request(x, "latency bins", reply, sizeof reply);
	if (r == RR_UNREACHABLE)
		return RTCTL_FAIL;
	if (r == RR_ERROR) {
		fprintf(stderr, "rtctl: %s\n", rtctl_reply_reason(reply));
		return RTCTL_FAIL;
	}
	static const char *const keys[] = { "cycles", "min_us", "avg_us", "p50_us", "p99_us",
					    "p99.9_us", "max_us", "overruns", "overflow",
					    "compute_p50_us", "compute_p99_us", "compute_max_us" };
	printf("rtloop wake-up latency (actual - planned):\n");
	for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
		const char *v = field(reply, keys[i]);
		if (v)
			printf("  %-16s %.*s\n", keys[i], (int)strcspn(v, " "), v);
	}
	uint64_t count[NEDGES + 1] = { 0 }, total = 0, max = 0;
	const char *b = field(reply, "bins");
	for (const char *p = b; p && *p && *p != ' ';) {
		char *end;
		long idx = -1;
		const char *colon = p + 4;
		if (strncmp(p, "over:", 5) != 0) {
			idx = strtol(p, &end, 10);
			colon = end;
		}
		if (*colon != ':') {
			fprintf(stderr, "rtctl: rtloop's latency reply has a malformed bin: %.20s\n", p);
			return RTCTL_FAIL;
		}
		uint64_t c = strtoull(colon + 1, &end, 10);
		size_t k = NEDGES; /* beyond the last edge, or rtloop's overflow */
		for (size_t e = 0; idx >= 0 && e + 1 < NEDGES; e++)
			if (idx >= edges_us[e] && idx < edges_us[e + 1])
				k = e;
		count[k] += c;
		total += c;
		p = *end == ',' ? end + 1 : end;
	}
	for (size_t k = 0; k <= NEDGES; k++)
		if (count[k] > max)
			max = count[k];
	printf("\n  %-16s %12s %8s %8s\n", "latency_us", "cycles", "%", "cum_%");
	uint64_t cum = 0;
	for (size_t k = 0; k < NEDGES; k++) {
		char range[32];
		if (k + 1 < NEDGES)
			snprintf(range, sizeof range, "[%ld, %ld)", edges_us[k], edges_us[k + 1]);
		else
			snprintf(range, sizeof range, ">= %ld", edges_us[k]);
		cum += count[k];
		if (!count[k] && (cum == 0 || cum == total))
			continue; /* the empty tails */
		int bar = max ? (int)(40 * count[k] / max) : 0;
		printf("  %-16s %12" PRIu64 " %8.3f %8.3f %.*s\n", range, count[k],
		       total ? 100.0 * (double)count[k] / (double)total : 0,
		       total ? 100.0 * (double)cum / (double)total : 0, bar,
		       "########################################");
	}
	if (count[NEDGES]) {
		/* rtloop's overflow bin: wake-ups beyond its histogram's range,
		 * counted in the total, so the cumulative column ends at 100 here */
		cum += count[NEDGES];
		printf("  %-16s %12" PRIu64 " %8.3f %8.3f (beyond the histogram)\n", "overflow",
		       count[NEDGES], total ? 100.0 * (double)count[NEDGES] / (double)total : 0,
		       total ? 100.0 * (double)cum / (double)total : 0);
	}
	const char *cy = field(reply, "cycles");
	uint64_t cycles = cy ? strtoull(cy, NULL, 10) : 0;
	if (cycles != total)
	{
		fprintf(stderr, "rtctl: rtloop's histogram holds %" PRIu64 " cycles, its summary %" PRIu64
				": the reply is inconsistent\n",
			total, cycles);
		return RTCTL_FAIL;
	}
	return RTCTL_OK;
}
