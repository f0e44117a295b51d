/*
 * plant_dyn.c - the plant's equations (see plant.h for the list): top-drive
 * speed loop, spring and damper, end stop, rock-bit torque, axial contact
 * and penetration, as the right-hand side of the ODE.
 *
 * Invariants
 *  - The end-stop force acts on the bit in the direction that reduces
 *    |windup|, like the spring; the servo absorbs the reaction (its speed
 *    loop is modelled as load-independent).
 *  - Penetration only while the bit turns forward and is on bottom.
 *  - No state: every value comes from the arguments and pl's constants.
 */
#include <math.h>

#include "tools/rigsim/plant_bit.h"
#include "tools/rigsim/plant_internal.h"

/* min/max for the hot path: libm's fmin/fmax are calls at -O2 (NaN rules);
 * the state is finite here. */
static inline double min2(double a, double b)
{
	return a < b ? a : b;
}

static inline double max2(double a, double b)
{
	return a > b ? a : b;
}

static inline double topdrive_accel(const struct plant_topdrive *td, double omega1,
				    double cmd)
{
	const double a = (cmd - omega1) / td->lag_s;
	return max2(-td->accel_max_rad_s2, min2(td->accel_max_rad_s2, a));
}

static inline double wob_of(const struct plant *pl, const double y[PLANT_NY],
			    const struct plant_input *in)
{
	if (pl->p.axial.mode == PLANT_AXIAL_FORCE)
		return max2(0.0, in->wob_cmd_n);
	const double carriage = (double)in->carriage_steps * pl->step_m;
	return pl->p.axial.k_ax_n_m * max2(0.0, carriage - y[PLANT_Y_ROCK]);
}

/* Stop torque on the bit in a contact mode (unclipped), 0 when free. */
static inline double stop_torque(const struct plant_rig *rig, double x, double xdot, int mode)
{
	if (mode == PLANT_MODE_STOP_POS)
		return rig->stop_k_nm_rad * (x - rig->stop_windup_rad) + rig->stop_c_nms_rad * xdot;
	if (mode == PLANT_MODE_STOP_NEG)
		return rig->stop_k_nm_rad * (x + rig->stop_windup_rad) + rig->stop_c_nms_rad * xdot;
	return 0.0;
}

void plant_rhs(const struct plant *pl, const double y[PLANT_NY], int mode,
	       const struct plant_input *in, double dy[PLANT_NY], struct plant_aux *aux)
{
	const struct plant_rig *rig = &pl->p.rig;
	const double w1 = y[PLANT_Y_OMEGA1];
	const double dw1 = topdrive_accel(&pl->p.topdrive, w1, in->omega1_cmd_rad_s);
	const double f2 = wob_of(pl, y, in);

	dy[PLANT_Y_THETA1] = w1;
	dy[PLANT_Y_OMEGA1] = dw1;
	double w2, tau_spring = 0.0, tau_stop = 0.0, tob;
	if (pl->p.sim.coupling == PLANT_COUPLING_RIGID) {
		w2 = w1;
		tob = plant_bit_torque_nm(&pl->p.rock, f2, w2);
		dy[PLANT_Y_WINDUP] = 0.0;
		dy[PLANT_Y_OMEGA2] = dw1;
	} else {
		w2 = y[PLANT_Y_OMEGA2];
		const double x = y[PLANT_Y_WINDUP];
		const double xdot = w1 - w2;
		tau_spring = rig->k_t_nm_rad * x + rig->c2_nms_rad * xdot;
		tau_stop = stop_torque(rig, x, xdot, mode);
		tob = plant_bit_torque_nm(&pl->p.rock, f2, w2);
		dy[PLANT_Y_WINDUP] = xdot;
		dy[PLANT_Y_OMEGA2] = (tau_spring + tau_stop - tob) / rig->j2_kg_m2;
	}
	dy[PLANT_Y_ROCK] = pl->pen_per_rad * f2 * max2(0.0, w2);
	if (aux) {
		aux->wob_n = f2;
		aux->tob_nm = tob;
		aux->tau_spring_nm = tau_spring;
		aux->tau_stop_nm = tau_stop;
	}
}

/* min(δ, F) for one side: > 0 exactly when that side is in contact. */
static inline double side_g(const struct plant_rig *rig, double x, double xdot, int side)
{
	const double delta = side * x - rig->stop_windup_rad;
	const double force = rig->stop_k_nm_rad * delta + rig->stop_c_nms_rad * side * xdot;
	return min2(delta, force);
}

int plant_contact_mode(const struct plant *pl, const double y[PLANT_NY])
{
	if (pl->p.sim.coupling == PLANT_COUPLING_RIGID)
		return PLANT_MODE_FREE;
	const double x = y[PLANT_Y_WINDUP];
	const double xdot = y[PLANT_Y_OMEGA1] - y[PLANT_Y_OMEGA2];
	if (x > 0.0 && side_g(&pl->p.rig, x, xdot, 1) > 0.0)
		return PLANT_MODE_STOP_POS;
	if (x < 0.0 && side_g(&pl->p.rig, x, xdot, -1) > 0.0)
		return PLANT_MODE_STOP_NEG;
	return PLANT_MODE_FREE;
}

double plant_contact_g(const struct plant *pl, const double y[PLANT_NY], int mode)
{
	const double x = y[PLANT_Y_WINDUP];
	const double xdot = y[PLANT_Y_OMEGA1] - y[PLANT_Y_OMEGA2];
	if (mode == PLANT_MODE_FREE)
		return -max2(side_g(&pl->p.rig, x, xdot, 1), side_g(&pl->p.rig, x, xdot, -1));
	return side_g(&pl->p.rig, x, xdot, mode);
}

void plant_constrain(struct plant *pl, double y[PLANT_NY])
{
	if (pl->p.sim.coupling == PLANT_COUPLING_RIGID) {
		y[PLANT_Y_WINDUP] = 0.0;
		y[PLANT_Y_OMEGA2] = y[PLANT_Y_OMEGA1];
	}
}
