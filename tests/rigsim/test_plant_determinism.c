/*
 * test_plant_determinism.c - reproducibility and the sensors: the same seed
 * and inputs give bit-identical sensor outputs (also after plant_reset and
 * through plant_run); another seed gives other noise; each channel's noise
 * is its own stream; sample rates, timestamps, noise level and
 * quantisation are as configured.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigsim/plant_fixture.h"
#include "tests/testutil.h"

#define NSTEPS 10000 /* 10 s at the default 1 ms step */

static struct plant pa, pb;

struct rec {
	struct plant_loadcell_sample lc[NSTEPS];
	struct plant_servo_sample sv[NSTEPS];
	struct plant_gyro_sample gy[NSTEPS / 10];
	size_t nlc, nsv, ngy;
	struct plant_truth last;
};
static struct rec ra, rb;

/* A scripted session in the steps mode: spin up, feed onto the rock, drill. */
static void input_at(size_t i, struct plant_input *in)
{
	const double t = (double)(i + 1) * 1e-3;
	in->omega1_cmd_rad_s = fmin(t, 1.0) * 100 * PF_RAD_S_PER_RPM;
	/* 1 mm/s until 50 steps past the face (1600 steps), then 0.08 mm/s */
	const double x = fmin(t * 1e-3, 1650 * 0.625e-6) + (t > 1.65 ? (t - 1.65) * 0.08e-3 : 0.0);
	in->carriage_steps = (int64_t)floor(x / 0.625e-6);
	in->wob_cmd_n = 0;
}

static void params_noisy(struct plant_params *p, int seed)
{
	pf_params(p);
	p->sensors.noise = true;
	p->axial.mode = PLANT_AXIAL_STEPS;
	p->sim.seed = seed;
}

static void record(struct plant *pl, struct rec *r, bool use_run)
{
	memset(r, 0, sizeof *r);
	struct plant_output o;
	memset(&o, 0, sizeof o); /* padding bytes too: r->last is compared bytewise */
	struct plant_input in;
	for (size_t i = 0; i < NSTEPS; i++) {
		input_at(i, &in);
		if (use_run)
			plant_run(pl, &in, 1, &o);
		else
			plant_step(pl, &in, &o);
		if (o.loadcell_fresh)
			r->lc[r->nlc++] = o.loadcell;
		if (o.servo_fresh)
			r->sv[r->nsv++] = o.servo;
		if (o.gyro_fresh && r->ngy < NSTEPS / 10)
			r->gy[r->ngy++] = o.gyro;
	}
	r->last = o.truth;
}

static void assert_same(const struct rec *a, const struct rec *b)
{
	assert_int_equal(a->nlc, b->nlc);
	assert_int_equal(a->nsv, b->nsv);
	assert_int_equal(a->ngy, b->ngy);
	assert_memory_equal(a->lc, b->lc, a->nlc * sizeof a->lc[0]);
	assert_memory_equal(a->sv, b->sv, a->nsv * sizeof a->sv[0]);
	assert_memory_equal(a->gy, b->gy, a->ngy * sizeof a->gy[0]);
	assert_memory_equal(&a->last, &b->last, sizeof a->last);
}

static void test_same_seed_identical(void **state)
{
	(void)state;
	struct plant_params p;
	params_noisy(&p, 1234);
	pf_init(&pa, &p);
	pf_init(&pb, &p);
	record(&pa, &ra, false);
	record(&pb, &rb, true);
	assert_same(&ra, &rb);
	/* it did drill with stick-slip, so the comparison covered real signals */
	assert_true(ra.last.wob_n > 5 && ra.last.depth_m > 0);
	/* reset restarts everything, noise included */
	plant_reset(&pb);
	record(&pb, &rb, false);
	assert_same(&ra, &rb);
}

static void test_other_seed_other_noise(void **state)
{
	(void)state;
	struct plant_params p;
	params_noisy(&p, 1234);
	pf_init(&pa, &p);
	params_noisy(&p, 1235);
	pf_init(&pb, &p);
	record(&pa, &ra, false);
	record(&pb, &rb, false);
	/* the model itself is the same: noise does not feed back */
	assert_memory_equal(&ra.last, &rb.last, sizeof ra.last);
	size_t diff_wob = 0, diff_w2 = 0, diff_w1 = 0;
	for (size_t i = 0; i < ra.nlc; i++)
		diff_wob += ra.lc[i].wob_n != rb.lc[i].wob_n;
	for (size_t i = 0; i < ra.nsv; i++)
		diff_w1 += ra.sv[i].omega1_rad_s != rb.sv[i].omega1_rad_s;
	for (size_t i = 0; i < ra.ngy; i++)
		diff_w2 += ra.gy[i].omega2_rad_s != rb.gy[i].omega2_rad_s;
	/* sigma 5 LSB: two draws round to the same LSB ~6% of the time */
	assert_true(diff_wob > ra.nlc * 8 / 10);
	assert_true(diff_w1 > ra.nsv * 8 / 10);
	assert_true(diff_w2 > ra.ngy * 8 / 10);
}

/* Changing the gyro's rate does not change the load cell's noise. */
static void test_streams_independent(void **state)
{
	(void)state;
	struct plant_params p;
	params_noisy(&p, 77);
	pf_init(&pa, &p);
	p.sensors.gyro_rate_hz = 50;
	pf_init(&pb, &p);
	record(&pa, &ra, false);
	record(&pb, &rb, false);
	assert_int_equal(ra.nlc, rb.nlc);
	assert_memory_equal(ra.lc, rb.lc, ra.nlc * sizeof ra.lc[0]);
	assert_int_equal(rb.ngy, NSTEPS / 20);
}

static void test_rates_and_times(void **state)
{
	(void)state;
	struct plant_params p;
	params_noisy(&p, 5);
	p.sensors.servo_rate_hz = 500;
	pf_init(&pa, &p);
	record(&pa, &ra, false);
	assert_int_equal(ra.nlc, NSTEPS);
	assert_int_equal(ra.nsv, NSTEPS / 2);
	assert_int_equal(ra.ngy, NSTEPS / 10);
	for (size_t k = 0; k < ra.nlc; k++) {
		assert_int_equal(ra.lc[k].seq, k);
		assert_true(fabs(ra.lc[k].t_s - (double)(k + 1) * 1e-3) < 1e-12);
	}
	for (size_t k = 0; k < ra.nsv; k++)
		assert_true(fabs(ra.sv[k].t_s - (double)(k + 1) * 2e-3) < 1e-12);
	for (size_t k = 0; k < ra.ngy; k++) {
		assert_int_equal(ra.gy[k].seq, k);
		assert_true(fabs(ra.gy[k].t_s - (double)(k + 1) * 1e-2) < 1e-12);
	}
	/* plant_run over one gyro period reports exactly one fresh gyro sample */
	plant_reset(&pa);
	struct plant_output o;
	const struct plant_input in = { 0 };
	plant_run(&pa, &in, 10, &o);
	assert_true(o.gyro_fresh && o.loadcell_fresh && o.servo_fresh);
	assert_int_equal(o.gyro.seq, 0);
	assert_int_equal(o.loadcell.seq, 9);
	plant_run(&pa, &in, 9, &o);
	assert_false(o.gyro_fresh);
}

/* At rest and off bottom every true value is 0: the readings are pure
 * noise, in whole LSBs, with the configured standard deviation. */
static void test_noise_and_quantisation(void **state)
{
	(void)state;
	struct plant_params p;
	params_noisy(&p, 9);
	pf_init(&pa, &p);
	const struct plant_input in = { .carriage_steps = 0 };
	struct plant_output o;
	const int n = 20000;
	double s = 0, ss = 0, sw = 0, sww = 0;
	for (int i = 0; i < n; i++) {
		plant_step(&pa, &in, &o);
		assert_true(o.loadcell_fresh);
		const double q = o.loadcell.wob_n / p.sensors.wob_lsb_n;
		assert_true(fabs(q - round(q)) < 1e-6);
		const double qw = o.servo.omega1_rad_s / p.sensors.omega1_lsb_rad_s;
		assert_true(fabs(qw - round(qw)) < 1e-6);
		s += o.loadcell.wob_n;
		ss += o.loadcell.wob_n * o.loadcell.wob_n;
		sw += o.servo.omega1_rad_s;
		sww += o.servo.omega1_rad_s * o.servo.omega1_rad_s;
	}
	/* quantisation adds lsb^2/12 to the variance */
	const double want = sqrt(0.05 * 0.05 + 0.01 * 0.01 / 12);
	const double sd = sqrt(ss / n - (s / n) * (s / n));
	assert_true(fabs(s / n) < 4 * 0.05 / sqrt(n));
	assert_true(fabs(sd - want) < 0.02 * want);
	const double want1 = sqrt(0.005 * 0.005 + 0.001 * 0.001 / 12);
	const double sd1 = sqrt(sww / n - (sw / n) * (sw / n));
	assert_true(fabs(sd1 - want1) < 0.02 * want1);

	/* noise off: exactly the quantised truth */
	p.sensors.noise = false;
	p.axial.mode = PLANT_AXIAL_FORCE;
	pf_init(&pa, &p);
	const struct plant_input in2 = { .omega1_cmd_rad_s = 10.0, .wob_cmd_n = 33.337 };
	for (int i = 0; i < 100; i++)
		plant_step(&pa, &in2, &o);
	assert_true(o.loadcell.wob_n == 0.01 * round(33.337 / 0.01));
	assert_true(o.servo.omega1_rad_s == 0.001 * round(o.truth.omega1_rad_s / 0.001));
	assert_true(o.loadcell.tob_nm == 1e-4 * round(o.truth.tob_nm / 1e-4));
}

/* Channels draw from distinct streams: WOB and TOB noise are uncorrelated. */
static void test_channels_uncorrelated(void **state)
{
	(void)state;
	struct plant_params p;
	params_noisy(&p, 3);
	p.sensors.wob_lsb_n = 0;
	p.sensors.tob_lsb_nm = 0;
	pf_init(&pa, &p);
	const struct plant_input in = { 0 };
	struct plant_output o;
	const int n = 20000;
	double sab = 0, saa = 0, sbb = 0;
	for (int i = 0; i < n; i++) {
		plant_step(&pa, &in, &o);
		const double a = o.loadcell.wob_n / 0.05, b = o.loadcell.tob_nm / 0.0005;
		sab += a * b;
		saa += a * a;
		sbb += b * b;
	}
	const double corr = sab / sqrt(saa * sbb);
	assert_true(fabs(corr) < 4.0 / sqrt(n));
}

/* The derivative cached at the end of a step is reused only when the next
 * step has the same input and contact mode: a run whose input changes every
 * step equals one where the cache is thrown away before every step. */
static void test_cache_transparent(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	pf_init(&pa, &p);
	pf_init(&pb, &p);
	/* from rest: stick-slip, with end-stop contacts, within seconds */
	struct plant_output oa, ob;
	memset(&oa, 0, sizeof oa);
	memset(&ob, 0, sizeof ob);
	for (int i = 0; i < 20000; i++) {
		/* alternate inputs, with repeats, so both reuse and refusal happen */
		const struct plant_input in = { .omega1_cmd_rad_s = 10.0 + ((i / 3) % 2) * 0.5,
						.wob_cmd_n = 50.0 + ((i / 7) % 2) * 20.0 };
		double y[PLANT_NY];
		plant_get_state(&pb, y);
		plant_set_state(&pb, y); /* drops the cache */
		plant_step(&pa, &in, &oa);
		plant_step(&pb, &in, &ob);
		assert_memory_equal(&oa.truth, &ob.truth, sizeof oa.truth);
	}
	assert_true(oa.truth.stop_contacts > 0); /* contact modes were crossed too */
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_same_seed_identical),
		cmocka_unit_test(test_other_seed_other_noise),
		cmocka_unit_test(test_streams_independent),
		cmocka_unit_test(test_rates_and_times),
		cmocka_unit_test(test_noise_and_quantisation),
		cmocka_unit_test(test_channels_uncorrelated),
		cmocka_unit_test(test_cache_transparent),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
