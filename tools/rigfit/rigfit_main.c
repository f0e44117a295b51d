/*
 * rigfit_main.c - the rigfit command line: dispatches to the verb named by
 * the first argument (severity, decay), else the law fit on a plateau
 * table or a recording. GSL's abort-on-error handler is turned off first:
 * every GSL status is checked where it is returned.
 *
 * Exit status: 0 ok, 1 fit failed / no usable data / output error, 2 usage
 * or input error.
 */
#include <string.h>

#include <gsl/gsl_errno.h>

#include "tools/rigfit/fit_verbs.h"

int main(int argc, char **argv)
{
	gsl_set_error_handler_off();
	if (argc >= 2 && !strcmp(argv[1], "severity"))
		return fit_cli_severity(argc - 1, argv + 1);
	if (argc >= 2 && !strcmp(argv[1], "decay"))
		return fit_cli_decay(argc - 1, argv + 1);
	return fit_cli_law(argc, argv);
}
