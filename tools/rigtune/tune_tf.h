/*
 * tune_tf.h - a loop transfer function with exact dead time: a rational
 * part, an optional zero-order hold and up to two pure delays,
 *
 *     L(s) = num(s)/den(s) * ZOH_T(s) * e^(-(tau_0 + tau_1) s),
 *     ZOH_T(s) = (1 - e^(-T s)) / (T s),
 *
 * its exact evaluation anywhere in the complex plane, its Padé
 * approximation (rational), and the parsing of `--num/--den` strings.
 *
 * Invariants
 *  - The ZOH and the delays are evaluated exactly (never approximated)
 *    by tune_tf_eval(); only tune_tf_pade() approximates, and says which
 *    orders it used.
 *  - The delays are kept apart (measurement path, force path) because
 *    their Padé approximants are applied one per delay, as in the paper;
 *    the exact response depends only on their sum.
 *  - A tf that passed tune_tf_check() is usable by every analysis: den is
 *    non-zero, and L(s) -> 0 as |s| -> inf in the closed right half plane,
 *    or, with neither hold nor delay, L is biproper.
 */
#ifndef RTRIG_RIGTUNE_TUNE_TF_H
#define RTRIG_RIGTUNE_TUNE_TF_H

#include <complex.h>
#include <stddef.h>

#include "tools/rigtune/tune_poly.h"

#define TUNE_TF_NDELAY 2
#define TUNE_ERR_MAX 256

struct tune_tf {
	struct tune_poly num, den;
	double zoh_s;                   /* hold period T; 0: no hold */
	double delay_s[TUNE_TF_NDELAY]; /* pure delays; 0: none */
};

/* Orders of a Padé approximation, one per element (0: element absent). */
struct tune_pade_orders {
	int zoh;
	int delay[TUNE_TF_NDELAY];
};

/* L = num/den, no hold, no delay. */
void tune_tf_rational(struct tune_tf *tf, const struct tune_poly *num, const struct tune_poly *den);

double tune_tf_delay_total(const struct tune_tf *tf);

/* Relative degree of L at infinity, counting the hold as one (its
 * magnitude falls as 2/(T|s|) in the right half plane). */
int tune_tf_rel_degree(const struct tune_tf *tf);

/* 0, or -1 with err saying why the tf cannot be analysed. */
int tune_tf_check(const struct tune_tf *tf, char err[TUNE_ERR_MAX]);

/* The hold alone, exact (a series near s = 0). */
double complex tune_zoh_eval(double t_s, double complex s);

/* L(s), exact. */
double complex tune_tf_eval(const struct tune_tf *tf, double complex s);

/* L(j w). */
double complex tune_tf_eval_jw(const struct tune_tf *tf, double w_rad_s);

/* den(s) + k num(s) ZOH(s) e^(-tau s): the exact characteristic function
 * of the loop closed with gain k (zero at closed-loop poles; entire). */
double complex tune_tf_charfn(const struct tune_tf *tf, double k, double complex s);

/* Padé orders whose phase error stays below tol_rad up to w_max for each
 * element (at least nmin each). */
void tune_tf_pade_orders(const struct tune_tf *tf, double w_max_rad_s, double tol_rad, int nmin,
			 struct tune_pade_orders *ord);

/* The rational approximation of tf with the given orders; out has no hold
 * and no delay. 0, or -1 on degree overflow. */
int tune_tf_pade(const struct tune_tf *tf, const struct tune_pade_orders *ord, struct tune_tf *out);

/* The paper's approximation: order 2 for the hold and for each delay. */
int tune_tf_pade2(const struct tune_tf *tf, struct tune_tf *out);

/* Parses "c0 c1 ..." (descending powers; spaces, commas or tabs between
 * numbers). 0, or -1 with err. */
int tune_tf_parse_poly(const char *text, struct tune_poly *p, char err[TUNE_ERR_MAX]);

/* The transfer function of `rigtune margins`: num, den strings and an
 * optional delay (s, >= 0). 0, or -1 with err. */
int tune_tf_from_strings(const char *num, const char *den, double delay_s, struct tune_tf *tf,
			 char err[TUNE_ERR_MAX]);

#endif
