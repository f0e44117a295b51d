/*
 * tune_fixture.h - helpers shared by rigtune's tests: tolerance checks with
 * readable failures, transfer functions from coefficient strings, and the
 * rig loop built from the default parameters with a chosen telemetry.
 *
 * Invariants
 *  - The rig comes from the schemas' defaults (the values PHYSICS.md
 *    states), never from constants repeated here; only the telemetry
 *    switches and the operating point are set by the test.
 */
#ifndef RTRIG_TESTS_RIGTUNE_TUNE_FIXTURE_H
#define RTRIG_TESTS_RIGTUNE_TUNE_FIXTURE_H

#include "tools/rigtune/tune_rig.h"
#include "tools/rigtune/tune_tf.h"

/* Fails the test when |got - want| > tol, printing what. */
void tf_close(double got, double want, double tol, const char *what);

/* num/den (descending coefficients) with a delay; asserts it parses. */
void tf_make(struct tune_tf *tf, const char *num, const char *den, double delay_s);

/* Default parameters; hold_s > 0 turns the hold on with that period,
 * t_d_s > 0 a direct telemetry delay, t_a_s > 0 a direct axial delay. */
void tf_params(struct plant_params *pp, struct ctl_params *cp, double hold_s, double t_d_s,
	       double t_a_s);

/* The rig loop at (wob_n, rpm) with that telemetry; asserts success. */
void tf_rig(struct tune_rig *rig, double hold_s, double t_d_s, double t_a_s, double wob_n,
	    double rpm);

#endif
