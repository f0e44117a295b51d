/*
 * plant_internal.h - what the plant's own files share and nobody else uses:
 * the right-hand side of the ODE, the end-stop contact modes and the
 * integrator step.
 *
 * Invariants
 *  - The right-hand side is smooth within one contact mode: in a contact
 *    mode the stop force is the unclipped Kelvin-Voigt law, in the free mode
 *    it is zero. Mode changes are the integrator's business (plant_step.c).
 */
#ifndef RTRIG_RIGSIM_PLANT_INTERNAL_H
#define RTRIG_RIGSIM_PLANT_INTERNAL_H

#include "tools/rigsim/plant.h"

enum plant_mode {
	PLANT_MODE_STOP_NEG = -1, /* windup beyond -stop_windup, stop pressing */
	PLANT_MODE_FREE = 0,
	PLANT_MODE_STOP_POS = 1,  /* windup beyond +stop_windup, stop pressing */
};

/* Forces that go with a derivative evaluation. */
struct plant_aux {
	double wob_n, tob_nm, tau_spring_nm, tau_stop_nm;
};

/* dy = f(y) in contact mode `mode` for input *in; aux may be NULL. */
void plant_rhs(const struct plant *pl, const double y[PLANT_NY], int mode,
	       const struct plant_input *in, double dy[PLANT_NY], struct plant_aux *aux);

/* The contact mode the state is in: a side's mode when the windup is beyond
 * the stop and the stop's force (stop_k δ + stop_c δ') is positive. */
int plant_contact_mode(const struct plant *pl, const double y[PLANT_NY]);

/* A continuous function of the state, >= 0 while in `mode` and <= 0 out of
 * it: the root-finding target for mode changes. */
double plant_contact_g(const struct plant *pl, const double y[PLANT_NY], int mode);

/* One integrator step of pl->h_s from pl->y with input *in; k1 (the
 * derivative at pl->y in its mode) may be given or NULL. Updates pl->y and
 * pl->events. */
void plant_integrate(struct plant *pl, const struct plant_input *in, const double *k1);

/* Sets windup 0 and omega2 = omega1 in rigid coupling; nothing otherwise. */
void plant_constrain(struct plant *pl, double y[PLANT_NY]);

#endif
