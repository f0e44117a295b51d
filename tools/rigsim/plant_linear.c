/*
 * plant_linear.c - linearisation at an operating point (plant_linear.h).
 *
 * Invariants
 *  - Numerically safe roots: complex pair from the discriminant, real pair
 *    through q = -(d + sign(d) sqrt(disc))/2 (no cancellation).
 */
#include <math.h>

#include "tools/rigsim/plant_bit.h"
#include "tools/rigsim/plant_linear.h"

void plant_quadratic_poles(double j, double d, double k, struct plant_pole pole[2])
{
	const double disc = d * d - 4.0 * j * k;
	if (disc < 0.0) {
		const double re = -d / (2.0 * j), im = sqrt(-disc) / (2.0 * j);
		pole[0] = (struct plant_pole){ re, im };
		pole[1] = (struct plant_pole){ re, -im };
		return;
	}
	const double q = -0.5 * (d + copysign(sqrt(disc), d));
	double r1 = q / j, r2 = (q != 0.0) ? k / q : 0.0;
	if (r2 > r1) {
		const double t = r1;
		r1 = r2;
		r2 = t;
	}
	pole[0] = (struct plant_pole){ r1, 0.0 };
	pole[1] = (struct plant_pole){ r2, 0.0 };
}

int plant_linearise(const struct plant_rig *rig, const struct plant_rock *rock, double wob_n,
		    double rpm, struct plant_linear *lin)
{
	const double omega = rpm / PLANT_RPM_PER_RAD_S;
	struct plant_bit_partials bp;
	if (plant_bit_partials(rock, wob_n, omega, &bp) < 0)
		return -1;

	lin->wob_n = wob_n;
	lin->rpm = rpm;
	lin->omega_rad_s = omega;
	lin->tau0_nm = bp.tau_nm;
	lin->a1_nm_n = bp.dtau_dwob_nm_n;
	lin->a2_nm_rpm = bp.dtau_drpm_nm_rpm;
	lin->a2_nms_rad = bp.dtau_domega_nms_rad;

	/* Equilibrium: k_t x + stop(x) = tau0 (omega1 = omega2, no damping). */
	double k = rig->k_t_nm_rad, d = bp.dtau_domega_nms_rad + rig->c2_nms_rad;
	double x = bp.tau_nm / rig->k_t_nm_rad;
	lin->on_stop = fabs(x) > rig->stop_windup_rad;
	if (lin->on_stop) {
		const double xs = copysign(rig->stop_windup_rad, x);
		x = (bp.tau_nm + rig->stop_k_nm_rad * xs) / (rig->k_t_nm_rad + rig->stop_k_nm_rad);
		k += rig->stop_k_nm_rad;
		d += rig->stop_c_nms_rad;
	}
	lin->windup0_rad = x;
	lin->j2_kg_m2 = rig->j2_kg_m2;
	lin->d_nms_rad = d;
	lin->k_nm_rad = k;
	lin->wn_rad_s = sqrt(k / rig->j2_kg_m2);
	lin->zeta = d / (2.0 * sqrt(k * rig->j2_kg_m2));
	plant_quadratic_poles(rig->j2_kg_m2, d, k, lin->pole);
	lin->sigma_s = lin->pole[0].re_s;
	lin->growth_time_s = lin->sigma_s != 0.0 ? 1.0 / lin->sigma_s : INFINITY;
	lin->stable = lin->sigma_s < 0.0;
	lin->gp_num[0] = -bp.dtau_dwob_nm_n;
	lin->gp_num[1] = 0.0;
	lin->gp_den[0] = rig->j2_kg_m2;
	lin->gp_den[1] = d;
	lin->gp_den[2] = k;
	return 0;
}
