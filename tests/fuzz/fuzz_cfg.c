/*
 * fuzz_cfg.c - libFuzzer target: the configuration loader (inih underneath,
 * our reader and schema checks on top) on arbitrary files against the real
 * schemas of every rig section (plant and controller), and the scenario
 * reader on the same bytes.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "tools/rigsim/offline.h"
#include "tools/rigsim/scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static char path[64];
	if (!path[0])
		snprintf(path, sizeof path, "/tmp/fuzz_cfg.%d", (int)getpid());
	FILE *f = fopen(path, "wb");
	if (!f)
		abort();
	if (size && fwrite(data, 1, size, f) != size)
		abort();
	if (fclose(f) != 0)
		abort();
	static struct offline_config c;
	char err[CFG_ERR_MAX];
	(void)offline_config_load(&c, path, NULL, 0, err);
	struct scn s;
	char serr[SCN_ERR_MAX];
	if (scn_load(path, &s, serr) == 0)
		scn_free(&s);
	return 0;
}
