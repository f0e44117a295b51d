/*
 * plant_bit.c - the smoothed rock-bit law and its derivatives (plant_bit.h).
 *
 * Invariants
 *  - The torque is computed as mu * exp(a ln F + b ln x) * (-expm1(-x/RPM0))
 *    with x = |RPM|: one log of each base, accurate for tiny x (expm1).
 *  - For x > 37 RPM0 the smoothing factor is 1 to double precision and is
 *    not computed (e^-37 < 2^-53).
 */
#include <math.h>

#include "tools/rigsim/plant_bit.h"

static inline double smoothing(double x_rpm, double rpm0)
{
	const double u = x_rpm / rpm0;
	return u > 37.0 ? 1.0 : -expm1(-u);
}

double plant_bit_torque_nm(const struct plant_rock *r, double wob_n, double omega_rad_s)
{
	if (!(wob_n > 0.0) || omega_rad_s == 0.0)
		return 0.0;
	const double x = fabs(omega_rad_s) * PLANT_RPM_PER_RAD_S;
	const double tau = r->mu * exp(r->a * log(wob_n) + r->b * log(x)) * smoothing(x, r->rpm0_rpm);
	return copysign(tau, omega_rad_s);
}

int plant_bit_partials(const struct plant_rock *r, double wob_n, double omega_rad_s,
		       struct plant_bit_partials *out)
{
	if (!(wob_n > 0.0) || omega_rad_s == 0.0 || !isfinite(omega_rad_s))
		return -1;
	const double x = fabs(omega_rad_s) * PLANT_RPM_PER_RAD_S;
	const double g = r->mu * exp(r->a * log(wob_n) + r->b * log(x)); /* unsmoothed */
	const double u = x / r->rpm0_rpm;
	const double s = smoothing(x, r->rpm0_rpm);
	const double ds_dx = exp(-u) / r->rpm0_rpm;
	const double mag = g * s;
	/* tau = sign(w) g(x) s(x): d tau/d RPM = g' s + g s' (even in speed). */
	const double dmag_dx = g * (r->b / x) * s + g * ds_dx;
	out->tau_nm = copysign(mag, omega_rad_s);
	out->dtau_dwob_nm_n = r->a * out->tau_nm / wob_n;
	out->dtau_drpm_nm_rpm = dmag_dx;
	out->dtau_domega_nms_rad = dmag_dx * PLANT_RPM_PER_RAD_S;
	return 0;
}

/* Magnitude of the law at x RPM, per unit mu F^a. */
static double shape(const struct plant_rock *r, double x)
{
	return exp(r->b * log(x)) * smoothing(x, r->rpm0_rpm);
}

double plant_bit_breakaway_nm(const struct plant_rock *r, double wob_n, double *at_rpm)
{
	/* x^b (1 - e^(-x/R0)) is unimodal for -1 < b < 0: golden-section search
	 * on ln x over [R0/1000, 1000 R0]. For b >= 0 it grows without bound
	 * and there is no breakaway peak: report the value at 1000 R0. */
	double lo = log(r->rpm0_rpm * 1e-3), hi = log(r->rpm0_rpm * 1e3);
	if (r->b >= 0.0) {
		if (at_rpm)
			*at_rpm = exp(hi);
		return plant_bit_torque_nm(r, wob_n, exp(hi) / PLANT_RPM_PER_RAD_S);
	}
	const double gr = (sqrt(5.0) - 1.0) / 2.0;
	double c = hi - gr * (hi - lo), d = lo + gr * (hi - lo);
	double fc = shape(r, exp(c)), fd = shape(r, exp(d));
	for (int i = 0; i < 200 && hi - lo > 1e-12; i++) {
		if (fc > fd) {
			hi = d;
			d = c;
			fd = fc;
			c = hi - gr * (hi - lo);
			fc = shape(r, exp(c));
		} else {
			lo = c;
			c = d;
			fc = fd;
			d = lo + gr * (hi - lo);
			fd = shape(r, exp(d));
		}
	}
	const double x = exp(0.5 * (lo + hi));
	if (at_rpm)
		*at_rpm = x;
	return plant_bit_torque_nm(r, wob_n, x / PLANT_RPM_PER_RAD_S);
}
