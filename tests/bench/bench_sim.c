/*
 * bench_sim.c - `make bench-sim`: the offline simulator's real-time factor
 * (simulated seconds per wall second) on one core, for a 600 s scenario at
 * the configured (converged) step, and beside it, in the same invocation,
 * the plant model alone stepped through the same 600 s with the same
 * commands held (the floor the model sets). Runs alternate, five of each;
 * medians are reported. Pinned to CPU 1 when it exists.
 */
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tools/rigsim/offline.h"
#include "tools/rigsim/plant.h"

#define RUNS 5

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double median(double *v, int n)
{
	qsort(v, (size_t)n, sizeof *v, cmp);
	return v[n / 2];
}

static double plant_only(const struct offline_config *cfg, double sim_s)
{
	static struct plant pl;
	char err[PLANT_ERR_MAX];
	if (plant_init(&pl, &cfg->plant, err) < 0) {
		fprintf(stderr, "bench-sim: plant: %s\n", err);
		exit(1);
	}
	plant_reset_equilibrium(&pl, 100 * 2 * M_PI / 60, 50, 0);
	struct plant_input in = { .omega1_cmd_rad_s = 100 * 2 * M_PI / 60,
				  .wob_cmd_n = 50,
				  .carriage_steps = 0 };
	struct plant_output out;
	const long per = plant_steps_per(&pl, cfg->ctl.control.period_s);
	const long periods = (long)(sim_s / cfg->ctl.control.period_s);
	double t0 = now_s();
	for (long k = 0; k < periods; k++)
		plant_run(&pl, &in, (uint32_t)per, &out);
	double wall = now_s() - t0;
	if (!(out.truth.t_s > 0)) /* keep the work observable */
		fprintf(stderr, "bench-sim: plant time did not advance\n");
	return sim_s / wall;
}

int main(int argc, char **argv)
{
	const char *ini = argc > 1 ? argv[1] : "config/sim.ini";
	const char *scn_path = argc > 2 ? argv[2] : "tests/bench/bench600.scn";
	cpu_set_t set;
	CPU_ZERO(&set);
	CPU_SET(1, &set);
	int pinned = sched_setaffinity(0, sizeof set, &set) == 0;
	static struct offline_config cfg;
	char err[CFG_ERR_MAX];
	if (offline_config_load(&cfg, ini, NULL, 0, err) < 0) {
		fprintf(stderr, "bench-sim: %s\n", err);
		return 2;
	}
	struct scn s;
	char serr[SCN_ERR_MAX];
	if (scn_load(scn_path, &s, serr) < 0) {
		fprintf(stderr, "bench-sim: %s\n", serr);
		return 2;
	}
	double full[RUNS], floor_[RUNS];
	static struct offline_result r;
	struct offline_opts o = { .decimate = 1 };
	for (int i = 0; i < RUNS; i++) {
		double t0 = now_s();
		if (offline_run(&cfg, &s, &o, &r, err) < 0) {
			fprintf(stderr, "bench-sim: %s\n", err);
			return 1;
		}
		full[i] = r.sim_s / (now_s() - t0);
		floor_[i] = plant_only(&cfg, r.sim_s);
	}
	scn_free(&s);
	double f = median(full, RUNS), p = median(floor_, RUNS);
	printf("bench-sim: %s, %.0f s simulated, control period %g s, plant step %g s, %s\n",
	       scn_path, r.sim_s, cfg.ctl.control.period_s, cfg.plant.sim.step_s,
	       pinned ? "pinned to CPU 1" : "not pinned (no CPU 1)");
	printf("  offline simulator (plant + controller + scenario)  %8.0fx real time  (runs: "
	       "%.0f..%.0f)\n",
	       f, full[0], full[RUNS - 1]);
	printf("  plant model alone, same span and step (baseline)   %8.0fx real time  (runs: "
	       "%.0f..%.0f)\n",
	       p, floor_[0], floor_[RUNS - 1]);
	printf("  ratio simulator / plant alone                      %8.2f\n", f / p);
	printf("  target >= 2000x real time: %s\n", f >= 2000 ? "met" : "NOT met");
	return 0;
}
