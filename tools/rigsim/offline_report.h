/*
 * offline_report.h - the offline simulator's summary, one line (or one JSON
 * object) per scenario phase: mean bit speed in RPM, SSS at the phase's end
 * and its maximum, mean WOB and TOB, TOB variation, largest windup in
 * degrees, end-stop contacts, trips, time stuck and reversed.
 */
#ifndef RTRIG_RIGSIM_OFFLINE_REPORT_H
#define RTRIG_RIGSIM_OFFLINE_REPORT_H

#include <stdio.h>

#include "tools/rigsim/offline.h"

struct offline_report_info {
	const char *scenario, *config;
	int seed;
	double wall_s;
};

void offline_report_text(FILE *f, const struct offline_result *r,
			 const struct offline_report_info *info);
void offline_report_json(FILE *f, const struct offline_result *r,
			 const struct offline_report_info *info);

#endif
