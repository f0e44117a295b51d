/*
 * plant.c - the plant model's life cycle and outputs (plant.h): init,
 * resets, the step that integrates, counts end-stop contacts and samples
 * the sensors.
 *
 * Invariants
 *  - pl->n counts steps since reset; time is n · h.
 *  - The derivative evaluated for the outputs at the end of a step is kept
 *    (FSAL) and reused as the next step's first stage only when the next
 *    input is identical; the state (hence the contact mode) is the one it
 *    was evaluated at, since only plant_set_state() and the resets change
 *    it between steps and they drop the cache. Reuse never changes results.
 *  - A contact is counted when |windup| goes beyond the stop after having
 *    been within it at the end of the previous step.
 */
#include <math.h>
#include <string.h>

#include "tools/rigsim/plant_bit.h"
#include "tools/rigsim/plant_internal.h"

static bool input_equal(const struct plant_input *a, const struct plant_input *b)
{
	return a->omega1_cmd_rad_s == b->omega1_cmd_rad_s && a->carriage_steps == b->carriage_steps &&
	       a->wob_cmd_n == b->wob_cmd_n;
}

static bool beyond_stop(const struct plant *pl)
{
	return pl->p.sim.coupling == PLANT_COUPLING_SPRING &&
	       fabs(pl->y[PLANT_Y_WINDUP]) > pl->p.rig.stop_windup_rad;
}

static void restart(struct plant *pl)
{
	pl->rock0_m = pl->y[PLANT_Y_ROCK];
	pl->n = 0;
	pl->touching = beyond_stop(pl);
	pl->stop_contacts = 0;
	pl->events = 0;
	pl->dy_valid = false;
	plant_sensors_reset(&pl->sensors, &pl->p.sensors, (uint64_t)pl->p.sim.seed, pl->h_s);
}

void plant_reset(struct plant *pl)
{
	for (int i = 0; i < PLANT_NY; i++)
		pl->y[i] = 0.0;
	pl->y[PLANT_Y_ROCK] = pl->p.axial.rock_face_m;
	restart(pl);
}

int plant_init(struct plant *pl, const struct plant_params *p, char err[PLANT_ERR_MAX])
{
	if (plant_params_check(p, err) < 0)
		return -1;
	memset(pl, 0, sizeof *pl);
	pl->p = *p;
	pl->h_s = p->sim.step_s;
	pl->step_m = plant_params_step_m(&p->axial);
	pl->pen_per_rad = p->axial.penetration_m_rev_n / (2.0 * M_PI);
	plant_reset(pl);
	return 0;
}

void plant_reset_equilibrium(struct plant *pl, double omega_rad_s, double wob_n,
			     int64_t carriage_steps)
{
	const struct plant_rig *rig = &pl->p.rig;
	const double f2 = fmax(0.0, wob_n);
	const double tau = plant_bit_torque_nm(&pl->p.rock, f2, omega_rad_s);
	double x = 0.0;
	if (pl->p.sim.coupling == PLANT_COUPLING_SPRING) {
		x = tau / rig->k_t_nm_rad;
		if (fabs(x) > rig->stop_windup_rad) {
			const double xs = copysign(rig->stop_windup_rad, x);
			x = (tau + rig->stop_k_nm_rad * xs) / (rig->k_t_nm_rad + rig->stop_k_nm_rad);
		}
	}
	pl->y[PLANT_Y_THETA1] = 0.0;
	pl->y[PLANT_Y_OMEGA1] = omega_rad_s;
	pl->y[PLANT_Y_WINDUP] = x;
	pl->y[PLANT_Y_OMEGA2] = omega_rad_s;
	if (pl->p.axial.mode == PLANT_AXIAL_STEPS)
		pl->y[PLANT_Y_ROCK] = (double)carriage_steps * pl->step_m - f2 / pl->p.axial.k_ax_n_m;
	else
		pl->y[PLANT_Y_ROCK] = pl->p.axial.rock_face_m;
	restart(pl);
}

long plant_steps_per(const struct plant *pl, double period_s)
{
	const double n = period_s / pl->h_s;
	const double r = nearbyint(n);
	if (r < 1.0 || fabs(n - r) > 1e-6 * r)
		return -1;
	return (long)r;
}

void plant_get_state(const struct plant *pl, double y[PLANT_NY])
{
	for (int i = 0; i < PLANT_NY; i++)
		y[i] = pl->y[i];
}

void plant_set_state(struct plant *pl, const double y[PLANT_NY])
{
	for (int i = 0; i < PLANT_NY; i++)
		pl->y[i] = y[i];
	plant_constrain(pl, pl->y);
	pl->touching = beyond_stop(pl);
	pl->dy_valid = false;
}

double plant_time_s(const struct plant *pl)
{
	return (double)pl->n * pl->h_s;
}

static void fill_truth(const struct plant *pl, const struct plant_input *in, int mode,
		       const double dy[PLANT_NY], const struct plant_aux *aux, struct plant_truth *t)
{
	const double *y = pl->y;
	t->t_s = plant_time_s(pl);
	t->theta1_rad = y[PLANT_Y_THETA1];
	t->omega1_rad_s = y[PLANT_Y_OMEGA1];
	t->domega1_rad_s2 = dy[PLANT_Y_OMEGA1];
	t->windup_rad = y[PLANT_Y_WINDUP];
	t->theta2_rad = y[PLANT_Y_THETA1] - y[PLANT_Y_WINDUP];
	t->omega2_rad_s = y[PLANT_Y_OMEGA2];
	t->domega2_rad_s2 = dy[PLANT_Y_OMEGA2];
	t->tau_spring_nm = aux->tau_spring_nm;
	t->tau_stop_nm = aux->tau_stop_nm;
	t->wob_n = aux->wob_n;
	t->tob_nm = aux->tob_nm;
	t->carriage_m = (double)in->carriage_steps * pl->step_m;
	t->rock_m = y[PLANT_Y_ROCK];
	t->depth_m = y[PLANT_Y_ROCK] - pl->rock0_m;
	t->stop_contact = mode != PLANT_MODE_FREE;
	t->stop_contacts = pl->stop_contacts;
	t->events = pl->events;
}

void plant_truth(const struct plant *pl, const struct plant_input *in, struct plant_truth *t)
{
	double dy[PLANT_NY];
	struct plant_aux aux;
	const int mode = plant_contact_mode(pl, pl->y);
	plant_rhs(pl, pl->y, mode, in, dy, &aux);
	fill_truth(pl, in, mode, dy, &aux, t);
}

/* Takes the samples due after step n. */
static void sample(struct plant *pl, const struct plant_aux *aux, struct plant_output *out)
{
	struct plant_sensor_set *s = &pl->sensors;
	const double t = plant_time_s(pl);
	if (pl->n % s->loadcell_every == 0) {
		s->loadcell.t_s = t;
		s->loadcell.seq = s->nloadcell++;
		s->loadcell.wob_n = plant_channel_read(&s->wob, aux->wob_n);
		s->loadcell.tob_nm = plant_channel_read(&s->tob, aux->tob_nm);
		if (out)
			out->loadcell_fresh = true;
	}
	if (pl->n % s->servo_every == 0) {
		s->servo.t_s = t;
		s->servo.seq = s->nservo++;
		s->servo.omega1_rad_s = plant_channel_read(&s->omega1, pl->y[PLANT_Y_OMEGA1]);
		if (out)
			out->servo_fresh = true;
	}
	if (pl->n % s->gyro_every == 0) {
		s->gyro.t_s = t;
		s->gyro.seq = s->ngyro++;
		s->gyro.omega2_rad_s = plant_channel_read(&s->omega2, pl->y[PLANT_Y_OMEGA2]);
		s->gyro.domega2_rad_s2 = plant_channel_read(&s->domega2, pl->dy[PLANT_Y_OMEGA2]);
		if (out)
			out->gyro_fresh = true;
	}
}

static void one_step(struct plant *pl, const struct plant_input *in, struct plant_output *out,
		     bool with_truth)
{
	const bool reuse = pl->dy_valid && input_equal(in, &pl->last_in);
	plant_integrate(pl, in, reuse ? pl->dy : NULL);
	pl->n++;

	const bool touching = beyond_stop(pl);
	if (touching && !pl->touching)
		pl->stop_contacts++;
	pl->touching = touching;

	struct plant_aux aux;
	const int mode = plant_contact_mode(pl, pl->y);
	plant_rhs(pl, pl->y, mode, in, pl->dy, &aux);
	pl->dy_valid = true;
	pl->last_in = *in;

	sample(pl, &aux, out);
	if (out && with_truth)
		fill_truth(pl, in, mode, pl->dy, &aux, &out->truth);
}

static void copy_samples(const struct plant *pl, struct plant_output *out)
{
	out->loadcell = pl->sensors.loadcell;
	out->servo = pl->sensors.servo;
	out->gyro = pl->sensors.gyro;
}

void plant_step(struct plant *pl, const struct plant_input *in, struct plant_output *out)
{
	if (out)
		out->loadcell_fresh = out->servo_fresh = out->gyro_fresh = false;
	one_step(pl, in, out, true);
	if (out)
		copy_samples(pl, out);
}

void plant_run(struct plant *pl, const struct plant_input *in, uint32_t nsteps,
	       struct plant_output *out)
{
	if (out)
		out->loadcell_fresh = out->servo_fresh = out->gyro_fresh = false;
	for (uint32_t i = 0; i < nsteps; i++)
		one_step(pl, in, out, i + 1 == nsteps);
	if (out && !nsteps)
		plant_truth(pl, in, &out->truth);
	if (out)
		copy_samples(pl, out);
}
