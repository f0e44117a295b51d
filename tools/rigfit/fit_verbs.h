/*
 * fit_verbs.h - rigfit's verbs, each a main() of its own over the
 * arguments after the verb: the law fit (`rigfit PLATEAUS.csv`,
 * `rigfit --recording RUN.csv`), `rigfit severity` and `rigfit decay`.
 * Each returns the process exit status: 0 ok, 1 fit failed or no usable
 * data, 2 usage or input error.
 */
#ifndef RTRIG_RIGFIT_FIT_VERBS_H
#define RTRIG_RIGFIT_FIT_VERBS_H

int fit_cli_law(int argc, char **argv);
int fit_cli_severity(int argc, char **argv);
int fit_cli_decay(int argc, char **argv);

#endif
