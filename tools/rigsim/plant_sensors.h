/*
 * plant_sensors.h - the rig's sensors as the plant model sees them: each
 * channel samples a true value at its own rate, adds seeded Gaussian noise
 * and quantises to its LSB.
 *
 *   load cell  WOB (N) and TOB (N·m)          1 kHz by default
 *   servo      omega1 (rad/s)                 1 kHz
 *   gyro       omega2 (rad/s), omega2' (rad/s²) 100 Hz (down-hole sensor)
 *
 * Invariants
 *  - Every channel owns a PRNG stream (the seed's stream jumped 1..5 times),
 *    so a channel's noise depends only on the seed and its own sample count.
 *  - Sample k of a sensor with period P steps is taken after step k·P.
 *  - With noise off, no random number is drawn; quantisation still applies.
 *  - LSB 0 means no quantisation; otherwise reading = lsb · round(v / lsb).
 */
#ifndef RTRIG_RIGSIM_PLANT_SENSORS_H
#define RTRIG_RIGSIM_PLANT_SENSORS_H

#include <stdbool.h>
#include <stdint.h>

#include "tools/rigsim/plant_params.h"
#include "tools/rigsim/prng.h"

struct plant_loadcell_sample {
	double t_s;
	uint64_t seq; /* 0 for the first sample after reset */
	double wob_n, tob_nm;
};

struct plant_servo_sample {
	double t_s;
	uint64_t seq;
	double omega1_rad_s;
};

struct plant_gyro_sample {
	double t_s;
	uint64_t seq;
	double omega2_rad_s, domega2_rad_s2;
};

struct plant_channel {
	struct prng g;
	double sigma; /* 0 when noise is off */
	double lsb;
};

struct plant_sensor_set {
	uint64_t loadcell_every, servo_every, gyro_every; /* period in steps */
	struct plant_channel wob, tob, omega1, omega2, domega2;
	struct plant_loadcell_sample loadcell;
	struct plant_servo_sample servo;
	struct plant_gyro_sample gyro;
	uint64_t nloadcell, nservo, ngyro; /* samples taken */
};

/* Periods from the rates (plant_params_check() has validated them), streams
 * from the seed, sample counts zeroed. */
void plant_sensors_reset(struct plant_sensor_set *s, const struct plant_sensors *cfg, uint64_t seed,
			 double step_s);

/* One reading of a channel: quantise(v + sigma · N(0,1)). */
double plant_channel_read(struct plant_channel *c, double v);

#endif
