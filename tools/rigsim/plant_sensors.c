/*
 * plant_sensors.c - sensor channels: rates, seeded noise, quantisation
 * (plant_sensors.h). The sampling itself (which true values, when) is done
 * by plant.c after each step.
 */
#include <math.h>

#include "tools/rigsim/plant_sensors.h"

static uint64_t every(double rate_hz, double step_s)
{
	const double n = nearbyint(1.0 / (rate_hz * step_s));
	return n < 1.0 ? 1 : (uint64_t)n;
}

static void channel_init(struct plant_channel *c, const struct prng *base, int jumps, bool noise,
			 double sigma, double lsb)
{
	c->g = *base;
	for (int i = 0; i < jumps; i++)
		prng_jump(&c->g);
	c->sigma = noise ? sigma : 0.0;
	c->lsb = lsb;
}

void plant_sensors_reset(struct plant_sensor_set *s, const struct plant_sensors *cfg, uint64_t seed,
			 double step_s)
{
	struct prng base;
	prng_seed(&base, seed);
	s->loadcell_every = every(cfg->loadcell_rate_hz, step_s);
	s->servo_every = every(cfg->servo_rate_hz, step_s);
	s->gyro_every = every(cfg->gyro_rate_hz, step_s);
	/* Stream order is part of the reproducibility contract: do not reorder. */
	channel_init(&s->wob, &base, 1, cfg->noise, cfg->wob_sigma_n, cfg->wob_lsb_n);
	channel_init(&s->tob, &base, 2, cfg->noise, cfg->tob_sigma_nm, cfg->tob_lsb_nm);
	channel_init(&s->omega1, &base, 3, cfg->noise, cfg->omega1_sigma_rad_s, cfg->omega1_lsb_rad_s);
	channel_init(&s->omega2, &base, 4, cfg->noise, cfg->omega2_sigma_rad_s, cfg->omega2_lsb_rad_s);
	channel_init(&s->domega2, &base, 5, cfg->noise, cfg->domega2_sigma_rad_s2,
		     cfg->domega2_lsb_rad_s2);
	s->loadcell = (struct plant_loadcell_sample){ 0 };
	s->servo = (struct plant_servo_sample){ 0 };
	s->gyro = (struct plant_gyro_sample){ 0 };
	s->nloadcell = s->nservo = s->ngyro = 0;
}

double plant_channel_read(struct plant_channel *c, double v)
{
	if (c->sigma > 0.0)
		v += c->sigma * prng_gauss(&c->g);
	if (c->lsb > 0.0)
		v = c->lsb * round(v / c->lsb);
	return v;
}
