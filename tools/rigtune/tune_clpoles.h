/*
 * tune_clpoles.h - closed-loop poles of 1 + k L(s) = 0 with the hold and
 * the delays: roots of the characteristic polynomial of a Padé
 * approximation of adequate order (GSL), each then refined by Newton's
 * method on the exact characteristic function
 *     den(s) + k num(s) ZOH(s) e^(-tau s)
 * (tune_tf_charfn), so the reported poles are those of the delayed loop,
 * not of its approximation.
 *
 * Invariants
 *  - Adequate order: each element's Padé order is the smallest whose
 *    phasor error is at most 0.01 at w_max = max(2 max|open-loop pole|,
 *    8/tau_total, 8/T) (capped at TUNE_PADE_MAXN; the orders are reported).
 *  - A root is "exact" when Newton converged (step or residual at the
 *    rounding floor, tune_clpoles.c) without moving more than half its
 *    size; roots that polish onto the same exact pole are merged. The abscissa (largest real part) is taken
 *    over exact poles; `uncertain` says that the rightmost Padé root did
 *    not polish, so the abscissa rests on the approximation there.
 *  - Sorted rightmost first; complex poles appear in conjugate pairs.
 */
#ifndef RTRIG_RIGTUNE_TUNE_CLPOLES_H
#define RTRIG_RIGTUNE_TUNE_CLPOLES_H

#include <complex.h>
#include <stdbool.h>

#include "tools/rigtune/tune_tf.h"

struct tune_clpoles {
	int n;
	double complex pole[TUNE_POLY_MAXDEG];
	bool exact[TUNE_POLY_MAXDEG];
	struct tune_pade_orders ord; /* Padé orders used */
	int degree;                  /* of the characteristic polynomial */
	double w_max_rad_s;          /* frequency the orders were chosen for */
	double abscissa_s;           /* largest real part, 1/s */
	double pade_abscissa_s;      /* the same before polishing */
	int n_rhp;                   /* poles with Re > 0 */
	bool uncertain;
};

/* Closed-loop poles of tf with gain k. 0, or -1 with err. */
int tune_clpoles_compute(const struct tune_tf *tf, double k, struct tune_clpoles *out,
			 char err[TUNE_ERR_MAX]);

/* Newton on the exact characteristic function from s0. Returns true when
 * converged (and *s holds the pole). */
bool tune_clpoles_polish(const struct tune_tf *tf, double k, double complex s0, double complex *s);

#endif
