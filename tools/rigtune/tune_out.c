/*
 * tune_out.c - checked output files (tune_out.h).
 */
#include <errno.h>
#include <string.h>

#include "tools/rigtune/tune_out.h"

FILE *tune_out_open(const char *path, char err[TUNE_ERR_MAX])
{
	FILE *f = fopen(path, "w");
	if (!f)
		snprintf(err, TUNE_ERR_MAX, "%s: cannot create: %s", path, strerror(errno));
	return f;
}

int tune_out_close(FILE *f, const char *path, char err[TUNE_ERR_MAX])
{
	const int werr = ferror(f);
	const int saved = errno;
	const int cerr = fclose(f);
	if (werr || cerr != 0) {
		snprintf(err, TUNE_ERR_MAX, "%s: write failed: %s", path,
			 strerror(cerr != 0 ? errno : (saved ? saved : EIO)));
		return -1;
	}
	return 0;
}

int tune_out_stdout_check(char err[TUNE_ERR_MAX])
{
	if (fflush(stdout) != 0 || ferror(stdout)) {
		snprintf(err, TUNE_ERR_MAX, "standard output: write failed: %s",
			 strerror(errno ? errno : EIO));
		return -1;
	}
	return 0;
}

int tune_out_path(char *path, size_t size, const char *prefix, const char *suffix,
		  char err[TUNE_ERR_MAX])
{
	const int n = snprintf(path, size, "%s%s", prefix, suffix);
	if (n < 0 || (size_t)n >= size) {
		snprintf(err, TUNE_ERR_MAX, "output path too long: %.64s...%s", prefix, suffix);
		return -1;
	}
	return 0;
}
