/*
 * tune_fixture.c - rigtune test helpers (tune_fixture.h).
 */
#include <math.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"

void tf_close(double got, double want, double tol, const char *what)
{
	if (!(fabs(got - want) <= tol)) {
		print_error("%s: got %.10g, want %.10g (|diff| %.3g > %.3g)\n", what, got, want,
			    fabs(got - want), tol);
		fail();
	}
}

void tf_make(struct tune_tf *tf, const char *num, const char *den, double delay_s)
{
	char err[TUNE_ERR_MAX];
	if (tune_tf_from_strings(num, den, delay_s, tf, err) < 0) {
		print_error("tf %s / %s: %s\n", num, den, err);
		fail();
	}
}

void tf_params(struct plant_params *pp, struct ctl_params *cp, double hold_s, double t_d_s,
	       double t_a_s)
{
	struct cfg_schema s[PLANT_NSCHEMAS + 1];
	char err[CFG_ERR_MAX];
	plant_params_schemas(pp, s);
	s[PLANT_NSCHEMAS] = ctl_params_schema(cp);
	if (cfg_defaults(s, PLANT_NSCHEMAS + 1, err) < 0) {
		print_error("defaults: %s\n", err);
		fail();
	}
	cp->telemetry.hold = hold_s > 0.0;
	if (hold_s > 0.0)
		cp->telemetry.hold_period_s = hold_s;
	cp->telemetry.delay = t_d_s > 0.0 ? CTL_DELAY_DIRECT : CTL_DELAY_OFF;
	if (t_d_s > 0.0)
		cp->telemetry.delay_s = t_d_s;
	cp->telemetry.axial_delay = t_a_s > 0.0 ? CTL_DELAY_DIRECT : CTL_DELAY_OFF;
	if (t_a_s > 0.0)
		cp->telemetry.axial_delay_s = t_a_s;
}

void tf_rig(struct tune_rig *rig, double hold_s, double t_d_s, double t_a_s, double wob_n,
	    double rpm)
{
	struct plant_params pp;
	struct ctl_params cp;
	char err[TUNE_ERR_MAX];
	tf_params(&pp, &cp, hold_s, t_d_s, t_a_s);
	if (tune_rig_from_params(&pp, &cp, wob_n, rpm, rig, err) < 0) {
		print_error("rig: %s\n", err);
		fail();
	}
}
