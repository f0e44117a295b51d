/*
 * tune_sampled.h - the rig loop as the sampled-data system it is when the
 * telemetry hold is on: the down-hole sample is taken every T, held, and
 * reaches the bit as a piecewise-constant force reference tau = t_d +
 * t_smp + t_a later. The continuous model's ZOH(s) = (1 - e^(-Ts))/(Ts)
 * (the paper's, and the loop every other analysis uses) keeps only the
 * base band of the sampler and neglects its aliases; this exact
 * discretisation does not, so it checks how far that approximation moves
 * the closed-loop poles.
 *
 * Model: x = [windup deviation, omega2, F, PI integral] (F and the integral
 * only with the WOB loop), x' = A x + B u with u the delayed held force
 * reference; the law samples y = -K domega2 - K zc omega2 = C x + D u.
 * With tau = N T + delta (0 <= delta < T) the input over [kT, (k+1)T) is
 * y[k-N-1] up to kT + delta and y[k-N] after, so
 *     x[k+1] = Phi x[k] + Gamma1 y[k-N-1] + Gamma0 y[k-N],
 * Phi = e^(AT), Gamma0 = int_0^(T-delta) e^(A s) ds B,
 * Gamma1 = e^(A(T-delta)) int_0^delta e^(A s) ds B; with the N+1 past
 * samples appended to the state the loop is one matrix whose eigenvalues
 * are the closed-loop poles z (continuous equivalent s = ln(z)/T).
 *
 * Invariants
 *  - Exact for the linearised loop (matrix exponentials by GSL's scaling
 *    and squaring, eigenvalues by its non-symmetric QR); only the gyro's
 *    and the control period's much faster sampling stay lumped in t_smp.
 *  - Stable iff every |z| < 1; decay rate = -ln(max |z|) / T.
 */
#ifndef RTRIG_RIGTUNE_TUNE_SAMPLED_H
#define RTRIG_RIGTUNE_TUNE_SAMPLED_H

#include <complex.h>
#include <stdbool.h>

#include "tools/rigtune/tune_rig.h"

struct tune_sampled {
	bool applies; /* false: no hold, the continuous model is the loop */
	bool stable;
	double decay_per_s;     /* -ln(max|z|)/T */
	double complex z_max;   /* the eigenvalue of largest modulus */
	double complex s_equiv; /* ln(z_max)/T, the continuous equivalent */
	int order;              /* size of the discrete loop matrix */
};

/* Analyses the design (K, zc) on rig. 0, or -1 with err. */
int tune_sampled_analyse(const struct tune_rig *rig, double k, double zc, struct tune_sampled *out,
			 char err[TUNE_ERR_MAX]);

#endif
