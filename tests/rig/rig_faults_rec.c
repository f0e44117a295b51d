/*
 * rig_faults_rec.c - test_rig_faults' recording (see rig_faults.h): when
 * each process was down, and `rtctl record`'s CSV judged against it: every
 * channel's sequence numbers without a hole, a gap or restart note only
 * for a channel of a process that was down, within the time it was down,
 * and one for each of its channels every time it was.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shm/channels.h"
#include "tests/rig/rig_faults.h"
#include "tests/testutil.h"

/* When each process was down (recording time base: CLOCK_MONOTONIC). */
#define MAX_DOWN 16
static struct down {
	int proc;
	int64_t from_ns, to_ns;
} downs[MAX_DOWN];
static int ndowns;

void rf_note_down(int proc, int64_t from_ns, int64_t to_ns)
{
	assert_true(ndowns < MAX_DOWN);
	downs[ndowns++] = (struct down){ proc, from_ns, to_ns };
}

/* The recording: no hole in any channel's sequence; gaps and restarts only
 * where a writer was down, within the time it was down. */
void rf_check_recording(void)
{
	FILE *f = fopen(rf_rec_csv, "r");
	if (!f)
		fail_msg("%s: %s", rf_rec_csv, strerror(errno));
	static char line[1 << 16];
	const char *chans[] = { CH_XBEE, CH_SERVO, CH_LOADCELL, CH_STEPPER, CH_CMD, CH_CTL,
				CH_TRUTH };
	enum { NCH = sizeof chans / sizeof chans[0] };
	const int owner_of[NCH] = { XB, SV, LC, SD, RTL, RTL, SIM };
	uint64_t last_seq[NCH] = { 0 }, rows[NCH] = { 0 };
	bool seen[NCH] = { false };
	bool gap_seen[MAX_DOWN][NCH] = { { false } };
	double t0_s = NAN; /* the recording's zero on CLOCK_MONOTONIC, from its header note */
	int holes = 0, stray = 0;
	while (fgets(line, sizeof line, f)) {
		if (line[0] == '#') {
			double from_s, to_s, at_s;
			char ch[32];
			const char *p = strstr(line, "since CLOCK_MONOTONIC ");
			if (p)
				t0_s = strtod(p + strlen("since CLOCK_MONOTONIC "), NULL);
			if (sscanf(line, "# t_s=%lf gap %31[^:]: no record for %*f s (window %*f s), "
					 "from t_s=%lf to %lf",
				   &at_s, ch, &from_s, &to_s) != 4 &&
			    sscanf(line, "# t_s=%lf restart %31[^:]: writer epoch %*u -> %*u (pid "
					 "%*d); no record from t_s=%lf to %lf",
				   &at_s, ch, &from_s, &to_s) != 4)
				continue;
			int k = -1;
			for (int c = 0; c < NCH; c++)
				if (strcmp(ch, chans[c]) == 0)
					k = c;
			assert_true(k >= 0);
			assert_false(isnan(t0_s));
			int d = -1;
			for (int j = 0; j < ndowns; j++)
				if (downs[j].proc == owner_of[k] &&
				    from_s + t0_s >= (double)downs[j].from_ns * 1e-9 - WINDOW_S &&
				    to_s + t0_s <= (double)downs[j].to_ns * 1e-9 + 5.0)
					d = j;
			print_message("recording: %s", line + 2);
			if (d < 0) {
				print_message("  ^ no process of %s was down then\n", ch);
				stray++;
			} else {
				gap_seen[d][k] = true;
			}
			continue;
		}
		char *save = NULL, *tok = strtok_r(line, ",", &save);
		if (!tok || strcmp(tok, "t_s") == 0)
			continue;
		const char *ch = strtok_r(NULL, ",", &save);
		const char *seq_s = strtok_r(NULL, ",", &save);
		if (!ch || !seq_s)
			continue;
		for (int c = 0; c < NCH; c++) {
			if (strcmp(ch, chans[c]) != 0)
				continue;
			uint64_t seq = strtoull(seq_s, NULL, 10);
			if (seen[c] && seq != last_seq[c] + 1) {
				if (holes++ < 10)
					print_message("recording: %s seq %" PRIu64 " after %" PRIu64 "\n",
						      ch, seq, last_seq[c]);
			}
			seen[c] = true;
			last_seq[c] = seq;
			rows[c]++;
		}
	}
	fclose(f);
	for (int c = 0; c < NCH; c++)
		print_message("recording: %s %" PRIu64 " rows\n", chans[c], rows[c]);
	if (holes || stray)
		rf_fail_with_logs("the recording has %d holes in a sequence and %d gap notes where "
			       "no writer was down",
			       holes, stray);
	/* every time a writer was down, each of its channels says so */
	for (int j = 0; j < ndowns; j++)
		for (int c = 0; c < NCH; c++)
			if (owner_of[c] == downs[j].proc && !gap_seen[j][c])
				fail_msg("the recording has no gap note for %s while %s was down", chans[c],
					 rf_names[downs[j].proc]);
}
