/*
 * rtctl_record.c - `rtctl record FILE.csv [--duration S] [--channels
 * LIST]`: the recorder (rtctl_rec.h) polled every few milliseconds until
 * the duration or an interrupt; Ctrl-C ends the file cleanly (exit 0).
 */
#include <string.h>

#include "tools/rtctl/rtctl_help.h"
#include "tools/rtctl/rtctl_rec.h"

#define POLL_S 0.005

int rtctl_record(const struct rtctl *x, int argc, char **argv)
{
	const char *path = NULL;
	double duration_s = 0;
	unsigned mask = RTCTL_REC_ALL;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
			if (rtctl_parse_seconds(argv[++i], &duration_s) < 0)
				return rtctl_usage_error("record", "--duration: \"%s\" is not a number "
							 "of seconds > 0", argv[i]);
		} else if (strcmp(argv[i], "--channels") == 0 && i + 1 < argc) {
			if (rtctl_rec_parse_channels(argv[++i], &mask) < 0)
				return RTCTL_USAGE;
		} else if (argv[i][0] == '-' || path) {
			return rtctl_usage_error("record", "unexpected argument \"%s\"", argv[i]);
		} else {
			path = argv[i];
		}
	}
	if (!path)
		return rtctl_usage_error("record", "expected the output file FILE.csv");
	rtctl_catch_signals();
	struct rtctl_rec *r = rtctl_rec_open(x, path, mask);
	if (!r)
		return RTCTL_FAIL;
	int64_t end_ns = duration_s > 0 ? bus_now_ns() + (int64_t)(duration_s * 1e9) : INT64_MAX;
	int rc = 0;
	while (!rtctl_interrupted() && bus_now_ns() < end_ns && rc == 0) {
		rtctl_sleep_s(POLL_S);
		rc = rtctl_rec_poll(r);
	}
	if (rtctl_rec_close(r) < 0)
		rc = -1;
	return rc ? RTCTL_FAIL : RTCTL_OK;
}
