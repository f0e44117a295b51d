/*
 * plant_linear.h - the plant linearised at an operating point (F0, RPM):
 * PHYSICS.md "Linearisation", the function rigtune builds on.
 *
 *   tau_b ≈ tau0 + a1 ΔF2 + a2 ΔRPM2            (a2 in N·m/RPM, paper eq. 8)
 *   a2_SI = a2 · 60/(2π)                         (N·m·s/rad)
 *   G_p(s) = Δω2/ΔF2 = −a1 s / (J2 s² + (a2_SI + c2) s + k)
 *
 * with k = k_t, or k_t + stop_k (and stop_c added to the damping) when the
 * equilibrium windup tau0/k_t lies beyond the end stop.
 *
 * Invariants
 *  - The derivatives are those of the law the model integrates, smoothing
 *    included; for RPM ≫ RPM0 they equal PHYSICS.md's closed forms
 *    a1 = a tau0/F0, a2 = b tau0/RPM to within e^(−RPM/RPM0).
 *  - The torsional mode only: top-drive speed held (ω1 = const), WOB the
 *    input (prescribed-force axial mode), spring coupling.
 *  - Pure: no state, no I/O, no allocation.
 */
#ifndef RTRIG_RIGSIM_PLANT_LINEAR_H
#define RTRIG_RIGSIM_PLANT_LINEAR_H

#include <stdbool.h>

#include "tools/rigsim/plant_params.h"

struct plant_pole {
	double re_s;     /* real part, 1/s */
	double im_rad_s; /* imaginary part, rad/s */
};

struct plant_linear {
	/* operating point */
	double wob_n, rpm, omega_rad_s;
	double tau0_nm;      /* tau_b at the point */
	double windup0_rad;  /* equilibrium windup theta1 - theta2 */
	bool on_stop;        /* windup0 beyond the end stop: stop in the stiffness */
	/* rock-bit law, linearised */
	double a1_nm_n;      /* d tau_b / d F2 */
	double a2_nm_rpm;    /* d tau_b / d RPM2 (paper's unit) */
	double a2_nms_rad;   /* d tau_b / d omega2 (SI) */
	/* J2 s² + D s + K */
	double j2_kg_m2, d_nms_rad, k_nm_rad;
	double wn_rad_s;     /* sqrt(K/J2) */
	double zeta;         /* D / (2 sqrt(K J2)); negative: unstable */
	struct plant_pole pole[2]; /* pole[0] has the larger real part; im >= 0 first */
	double sigma_s;      /* largest real part (growth rate > 0, decay < 0) */
	double growth_time_s; /* 1/sigma: e-folding growth time if > 0, minus the
			       * decay time constant if < 0, infinite if sigma = 0 */
	bool stable;         /* sigma < 0 */
	/* G_p(s) coefficients, descending powers of s */
	double gp_num[2];    /* −a1, 0 */
	double gp_den[3];    /* J2, D, K */
};

/* Linearises at wob_n > 0 and rpm != 0 (bit speed in RPM, the paper's
 * operating-point unit). Returns 0, or -1 (lin untouched) when off bottom or
 * at zero speed. */
int plant_linearise(const struct plant_rig *rig, const struct plant_rock *rock, double wob_n,
		    double rpm, struct plant_linear *lin);

/* Roots of j s² + d s + k (j > 0), the larger real part first. */
void plant_quadratic_poles(double j, double d, double k, struct plant_pole pole[2]);

#endif
