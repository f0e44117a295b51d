/*
 * plant_bit.h - the smoothed rock-bit law (PHYSICS.md "Rock-bit law"):
 *
 *   tau_b = sign(w2) mu F2^a |RPM2|^b (1 - exp(-|RPM2| / RPM0))   for F2 > 0
 *   tau_b = 0                                                       for F2 <= 0
 *
 * The only place where speed is converted to RPM (the law's fitted units).
 *
 * Invariants
 *  - Odd in speed, zero at zero speed and off bottom; finite everywhere for
 *    b > -1 (near zero it behaves as |RPM2|^(1+b) / RPM0).
 *  - No static friction: the torque is a function of speed and force only.
 *  - Pure functions: no state, no I/O.
 */
#ifndef RTRIG_RIGSIM_PLANT_BIT_H
#define RTRIG_RIGSIM_PLANT_BIT_H

#include <math.h>

#include "tools/rigsim/plant_params.h"

#define PLANT_RPM_PER_RAD_S (60.0 / (2.0 * M_PI))

/* tau_b in N·m for WOB wob_n (N) and bit speed omega_rad_s (rad/s). */
double plant_bit_torque_nm(const struct plant_rock *r, double wob_n, double omega_rad_s);

/* The law and its exact partial derivatives, smoothing included. */
struct plant_bit_partials {
	double tau_nm;            /* tau_b */
	double dtau_dwob_nm_n;    /* d tau_b / d F2 */
	double dtau_drpm_nm_rpm;  /* d tau_b / d RPM2 (the paper's a2 unit) */
	double dtau_domega_nms_rad; /* d tau_b / d omega2, SI */
};

/* Partials at (wob_n > 0, omega_rad_s != 0). Returns 0, or -1 off bottom or
 * at zero speed (where the law is not differentiable). */
int plant_bit_partials(const struct plant_rock *r, double wob_n, double omega_rad_s,
		       struct plant_bit_partials *out);

/* Breakaway (peak) torque of the law at WOB wob_n: the maximum over speed,
 * found numerically (0.640 mu F^a RPM0^b for b = -0.49), and the speed in
 * RPM where it occurs. */
double plant_bit_breakaway_nm(const struct plant_rock *r, double wob_n, double *at_rpm);

#endif
