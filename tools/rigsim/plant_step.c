/*
 * plant_step.c - the fixed-step integrator: classical RK4 whose step is
 * split at end-stop mode changes.
 *
 * Within a step the contact mode is frozen at the mode of the step's start
 * state, so the right-hand side is smooth on the whole RK4 stencil. When the
 * end state is in another mode, the time of the change is found on the RK4
 * map tau -> y(tau) (a smooth function of the sub-step length) by the
 * Illinois variant of regula falsi on plant_contact_g(), bracketed and
 * classified by plant_contact_mode(); the step is cut at the first point of
 * the bracket that lies in the new mode, and the rest of the step is
 * integrated in that mode.
 *
 * Invariants
 *  - Bounded work: at most PLANT_MAX_EVENTS located changes per step and
 *    PLANT_ROOT_ITERS root iterations each; past them the step completes in
 *    the current mode (never seen with a resolved step, see plant_params_check).
 *  - After a located change the state is on the new mode's side, so the next
 *    sub-step starts in the mode plant_contact_mode() reports.
 *  - No allocation, no I/O.
 */
#include <math.h>

#include "tools/rigsim/plant_internal.h"

#define PLANT_ROOT_ITERS 60

/* y1 = RK4 step of length tau from y0 in `mode`, k1 = f(y0) given. */
static void rk4(const struct plant *pl, const double y0[PLANT_NY], const double k1[PLANT_NY],
		double tau, int mode, const struct plant_input *in, double y1[PLANT_NY])
{
	double k2[PLANT_NY], k3[PLANT_NY], k4[PLANT_NY], yt[PLANT_NY];
	const double half = 0.5 * tau;
	for (int i = 0; i < PLANT_NY; i++)
		yt[i] = y0[i] + half * k1[i];
	plant_rhs(pl, yt, mode, in, k2, NULL);
	for (int i = 0; i < PLANT_NY; i++)
		yt[i] = y0[i] + half * k2[i];
	plant_rhs(pl, yt, mode, in, k3, NULL);
	for (int i = 0; i < PLANT_NY; i++)
		yt[i] = y0[i] + tau * k3[i];
	plant_rhs(pl, yt, mode, in, k4, NULL);
	const double sixth = tau / 6.0;
	for (int i = 0; i < PLANT_NY; i++)
		y1[i] = y0[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
}

/*
 * The sub-step length in (0, tau_max] at which the state leaves `mode`,
 * knowing that y(tau_max) = y_out is out of it. Returns the smallest length
 * found out of the mode, with its state in y_new.
 */
static double locate(const struct plant *pl, const double y0[PLANT_NY], const double k1[PLANT_NY],
		     double tau_max, int mode, const struct plant_input *in,
		     const double y_out[PLANT_NY], double y_new[PLANT_NY])
{
	double t_in = 0.0, t_out = tau_max;
	double g_in = plant_contact_g(pl, y0, mode), g_out = plant_contact_g(pl, y_out, mode);
	for (int i = 0; i < PLANT_NY; i++)
		y_new[i] = y_out[i];
	const double tol = 1e-9 * tau_max;
	int side = 0; /* which end was kept last (Illinois) */
	for (int it = 0; it < PLANT_ROOT_ITERS && t_out - t_in > tol; it++) {
		double t;
		if (g_in > 0.0 && g_out < 0.0)
			t = t_in + (t_out - t_in) * g_in / (g_in - g_out);
		else
			t = 0.5 * (t_in + t_out);
		/* stay strictly inside the bracket so it always shrinks */
		const double margin = 0.01 * (t_out - t_in);
		t = fmin(fmax(t, t_in + margin), t_out - margin);
		double y[PLANT_NY];
		rk4(pl, y0, k1, t, mode, in, y);
		const double g = plant_contact_g(pl, y, mode);
		if (plant_contact_mode(pl, y) == mode) {
			t_in = t;
			g_in = fmax(g, 0.0);
			if (side == -1)
				g_out *= 0.5;
			side = -1;
		} else {
			t_out = t;
			g_out = fmin(g, 0.0);
			for (int i = 0; i < PLANT_NY; i++)
				y_new[i] = y[i];
			if (side == 1)
				g_in *= 0.5;
			side = 1;
		}
	}
	return t_out;
}

void plant_integrate(struct plant *pl, const struct plant_input *in, const double *k1_given)
{
	double y0[PLANT_NY], k1[PLANT_NY], y1[PLANT_NY];
	for (int i = 0; i < PLANT_NY; i++)
		y0[i] = pl->y[i];
	double left = pl->h_s;
	int mode = plant_contact_mode(pl, y0);
	if (k1_given)
		for (int i = 0; i < PLANT_NY; i++)
			k1[i] = k1_given[i];
	else
		plant_rhs(pl, y0, mode, in, k1, NULL);

	for (int ev = 0;; ev++) {
		rk4(pl, y0, k1, left, mode, in, y1);
		if (ev == PLANT_MAX_EVENTS || plant_contact_mode(pl, y1) == mode)
			break;
		double y_new[PLANT_NY];
		const double t = locate(pl, y0, k1, left, mode, in, y1, y_new);
		pl->events++;
		left -= t;
		for (int i = 0; i < PLANT_NY; i++)
			y0[i] = y_new[i];
		plant_constrain(pl, y0);
		if (left < 0.0)
			left = 0.0;
		mode = plant_contact_mode(pl, y0);
		plant_rhs(pl, y0, mode, in, k1, NULL);
	}
	plant_constrain(pl, y1);
	for (int i = 0; i < PLANT_NY; i++)
		pl->y[i] = y1[i];
}
