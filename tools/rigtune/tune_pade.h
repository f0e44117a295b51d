/*
 * tune_pade.h - Padé approximants of a pure delay and of the zero-order
 * hold, and the choice of an adequate order.
 *
 *   e^(-tau s) ~ P_n(s) / Q_n(s),  Q_n(s) = sum_k c_k (tau s)^k,
 *                                  P_n(s) = sum_k c_k (-tau s)^k,
 *   c_k = (2n - k)! n! / ((2n)! k! (n - k)!)
 *   (n = 2: (tau^2 s^2 - 6 tau s + 12) / (tau^2 s^2 + 6 tau s + 12), the paper's eq. 12)
 *
 *   ZOH(s) = (1 - e^(-T s)) / (T s) ~ (Q_n - P_n) / (T s Q_n)
 *   (n = 2: 12 / (T^2 s^2 + 6 T s + 12), the paper's eq. 14)
 *
 * Invariants
 *  - On s = j w the delay approximant is all-pass (|P_n/Q_n| = 1); its
 *    error is pure phase. Near w = 0 that error is
 *        (n!)^2 / ((2n)! (2n+1)!) (w tau)^(2n+1)   (+ higher order),
 *    which tests/rigtune/test_tune_pade.c checks.
 *  - tau = 0 gives exactly 1 / 1 (and T = 0 a hold of 1 / 1).
 *  - Pure: no state, no allocation.
 */
#ifndef RTRIG_RIGTUNE_TUNE_PADE_H
#define RTRIG_RIGTUNE_TUNE_PADE_H

#include "tools/rigtune/tune_poly.h"

#define TUNE_PADE_MAXN 12

/* Order-n approximant of e^(-tau s), 1 <= n <= TUNE_PADE_MAXN. 0 or -1. */
int tune_pade_delay(double tau_s, int n, struct tune_poly *num, struct tune_poly *den);

/* Order-n approximant of the ZOH of period T (numerator degree n-1). */
int tune_pade_zoh(double t_s, int n, struct tune_poly *num, struct tune_poly *den);

/* |e^(-j x) - P_n(j x)/Q_n(j x)| for x = w tau (rad): the chord between the
 * exact and approximate unit phasors, 2 sin(phase error / 2). */
double tune_pade_error(int n, double x);

/* The leading coefficient of the low-frequency phase error above. */
double tune_pade_error_coeff(int n);

/* Smallest order in [nmin, TUNE_PADE_MAXN] whose error at x_max is at most
 * tol; TUNE_PADE_MAXN if none is. */
int tune_pade_order(double x_max, double tol, int nmin);

#endif
