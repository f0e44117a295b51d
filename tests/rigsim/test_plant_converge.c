/*
 * test_plant_converge.c - the integrator step is converged: at the defaults
 * (50 N prescribed, 100 RPM, started from the equilibrium with a 0.01 rad/s
 * perturbation, limit cycle developed after about 60 s) halving the step
 * changes the stick-slip period and SSS by less than 0.5%. Also checks that
 * the developed limit cycle is the one PHYSICS.md describes, and reports
 * the model's cost per simulated second.
 */
#include <math.h>
#include <stdlib.h>

#include "tests/rigsim/plant_fixture.h"
#include "tests/testutil.h"

#define T_END_S 85.0
#define T_FROM_S 65.0 /* analysis window [T_FROM_S, T_END_S] */
#define DT_REC_S 0.001 /* both runs are recorded on the same 1 ms grid */

static struct plant pl;

struct run {
	double h_s;
	struct pf_cycle c;
	double sss5;          /* PHYSICS.md's SSS over the last 5 s */
	double max_windup_rad;
	uint64_t contacts, events;
	double cpu_per_sim_s; /* CPU seconds per simulated second */
};

static void simulate(double h_s, struct run *r)
{
	struct plant_params p;
	pf_params(&p);
	p.sim.step_s = h_s;
	pf_init(&pl, &p);
	const double w = 100 * PF_RAD_S_PER_RPM;
	plant_reset_equilibrium(&pl, w, 50, 0);
	double y[PLANT_NY];
	plant_get_state(&pl, y);
	y[PLANT_Y_OMEGA2] += 0.01;
	plant_set_state(&pl, y);

	const long per_rec = plant_steps_per(&pl, DT_REC_S);
	assert_true(per_rec >= 1);
	const size_t nrec = (size_t)llround(T_END_S / DT_REC_S);
	const size_t i0 = (size_t)llround(T_FROM_S / DT_REC_S);
	double *w2 = malloc(nrec * sizeof *w2);
	assert_non_null(w2);
	const struct plant_input in = { .omega1_cmd_rad_s = w, .wob_cmd_n = 50 };
	struct plant_output o;
	r->max_windup_rad = 0;
	uint64_t contacts0 = 0;
	const double c0 = pf_cpu_s();
	for (size_t i = 0; i < nrec; i++) {
		plant_run(&pl, &in, (uint32_t)per_rec, &o);
		w2[i] = o.truth.omega2_rad_s;
		if (i == i0)
			contacts0 = o.truth.stop_contacts;
		if (i >= i0)
			r->max_windup_rad = fmax(r->max_windup_rad, fabs(o.truth.windup_rad));
	}
	r->cpu_per_sim_s = (pf_cpu_s() - c0) / T_END_S;
	r->h_s = h_s;
	r->contacts = o.truth.stop_contacts - contacts0;
	r->events = o.truth.events;
	assert_int_equal(pf_limit_cycle(w2 + i0, nrec - i0, T_FROM_S, DT_REC_S, w, &r->c), 0);
	r->sss5 = pf_sss_window(w2, nrec - (size_t)llround(5.0 / DT_REC_S), nrec);
	free(w2);
	print_message("    step %.3g ms: period %.6f s, SSS %.6f (5 s window %.4f), omega2 "
		      "%.4f..%.4f rad/s, mean %.5f, %d cycles, %llu stop contacts, max windup "
		      "%.3f°, %.0f us CPU per simulated s\n",
		      h_s * 1e3, r->c.period_s, r->c.sss, r->sss5, r->c.min_rad_s, r->c.max_rad_s,
		      r->c.mean_rad_s, r->c.ncycles, (unsigned long long)r->contacts,
		      r->max_windup_rad * 180 / M_PI, r->cpu_per_sim_s * 1e6);
}

static double rel(double a, double b)
{
	return fabs(a - b) / fabs(b);
}

static void test_step_convergence(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	const double h = p.sim.step_s; /* the shipped default */
	struct run r1, r2, r4;
	simulate(h, &r1);
	simulate(h / 2, &r2);
	simulate(h / 4, &r4);
	const double dp = rel(r1.c.period_s, r2.c.period_s), ds = rel(r1.c.sss, r2.c.sss);
	const double dp2 = rel(r2.c.period_s, r4.c.period_s), ds2 = rel(r2.c.sss, r4.c.sss);
	print_message("    halving %.3g ms: period changes %.2e, SSS %.2e; halving again: %.2e, "
		      "%.2e\n",
		      h * 1e3, dp, ds, dp2, ds2);
	assert_true(dp < 0.005);
	assert_true(ds < 0.005);
	assert_true(dp2 < 0.005);
	assert_true(ds2 < 0.005);
}

/* PHYSICS.md: "SSS above 1, a period near 1 s, the bit briefly reversing,
 * and the windup reaching the 120° end stop". */
static void test_default_limit_cycle(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	struct run r;
	simulate(p.sim.step_s, &r);
	const double w = 100 * PF_RAD_S_PER_RPM;
	assert_true(r.c.ncycles >= 15);
	/* whole cycles of a bounded windup: the mean bit speed is the top speed */
	assert_true(rel(r.c.mean_rad_s, w) < 0.002);
	assert_true(r.c.sss > 1.0);
	assert_true(r.c.period_s > 0.8 && r.c.period_s < 1.2);
	assert_true(r.c.min_rad_s < 0.0);
	assert_true(r.max_windup_rad > 2 * M_PI / 3);
	assert_true(r.max_windup_rad < 2 * M_PI / 3 + 2.0 * M_PI / 180);
	assert_true(r.contacts >= (uint64_t)r.c.ncycles);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_step_convergence),
		cmocka_unit_test(test_default_limit_cycle),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
