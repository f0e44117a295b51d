/*
 * plant.h - the benchtop rig's plant model (DESIGN §6, PHYSICS.md): top
 * drive, torsion spring with its end stop, bit, rock-bit law, axial path and
 * sensors, stepped by a fixed-step integrator. Pure C: no I/O, and nothing
 * is allocated (struct plant is the caller's, embedded or static).
 *
 * State vector y (integrated, SI):
 *   theta1_rad     top-drive angle                             rad
 *   omega1_rad_s   top-drive speed                             rad/s
 *   windup_rad     theta1 - theta2 (0 in rigid coupling)       rad
 *   omega2_rad_s   bit speed (= omega1 in rigid coupling)      rad/s
 *   rock_m         rock-face position along the feed axis,     m
 *                  from the carriage zero (grows as the bit drills)
 *
 * Dynamics (spring coupling):
 *   theta1' = omega1
 *   omega1' = clamp((omega1_cmd - omega1) / lag, ±accel_max)      speed loop
 *   windup' = omega1 - omega2
 *   J2 omega2' = k_t windup + c2 windup' + tau_stop - tau_b(F2, omega2)
 *   rock'   = penetration · F2 · max(omega2, 0) / 2π
 *   tau_stop = sign(windup) · max(0, stop_k δ + stop_c δ'),  δ = |windup| - stop_windup > 0
 *   F2 = k_ax · max(0, carriage - rock)     carriage = steps · pitch / (steps_per_rev · microsteps)
 *   F2 = max(0, wob_cmd)                    in the prescribed-force axial mode
 * Rigid coupling: omega2 = omega1, windup = 0, the servo carries tau_b.
 *
 * Integrator: classical RK4 with a fixed step (plant.step_s). The end stop
 * is handled as an event: within a step the contact mode is frozen, a change
 * of mode is located by root finding on the step length and the step is
 * split there, so the contact force is smooth on every sub-step.
 *
 * Inputs (struct plant_input), held constant over a step:
 *   omega1_cmd_rad_s   top-drive speed command                   rad/s
 *   carriage_steps     lead-screw position in microsteps         (axial steps mode)
 *   wob_cmd_n          prescribed weight on bit                  N  (axial force mode)
 *
 * Outputs (struct plant_output): the true state and forces after the step,
 * and each sensor's latest sample with a fresh flag:
 *   load cell  WOB (N), TOB (N·m)            at sensors.loadcell_rate_hz
 *   servo      omega1 (rad/s)                at sensors.servo_rate_hz
 *   gyro       omega2 (rad/s), omega2' (rad/s²)  at sensors.gyro_rate_hz
 * Sensor k of period P is sampled at t = k·P (k ≥ 1): true value, plus
 * seeded Gaussian noise, quantised to its LSB.
 *
 * Invariants
 *  - Deterministic: the outputs depend only on the parameters (seed
 *    included) and the sequence of inputs; plant_reset() restarts the noise.
 *  - Time is step_index · step_s (no accumulated rounding).
 *  - plant_step() and plant_run() allocate nothing, do no I/O and take
 *    bounded time (at most PLANT_MAX_EVENTS events per step).
 */
#ifndef RTRIG_RIGSIM_PLANT_H
#define RTRIG_RIGSIM_PLANT_H

#include <stdbool.h>
#include <stdint.h>

#include "tools/rigsim/plant_params.h"
#include "tools/rigsim/plant_sensors.h"

enum plant_y {
	PLANT_Y_THETA1,
	PLANT_Y_OMEGA1,
	PLANT_Y_WINDUP,
	PLANT_Y_OMEGA2,
	PLANT_Y_ROCK,
	PLANT_NY
};

#define PLANT_MAX_EVENTS 4 /* contact changes located per step */

struct plant_input {
	double omega1_cmd_rad_s;
	int64_t carriage_steps;
	double wob_cmd_n;
};

/* The model's true state and forces at time t_s (the `truth` channel). */
struct plant_truth {
	double t_s;
	double theta1_rad, omega1_rad_s, domega1_rad_s2;
	double theta2_rad, omega2_rad_s, domega2_rad_s2;
	double windup_rad;       /* theta1 - theta2 */
	double tau_spring_nm;    /* spring + damper torque on the bit */
	double tau_stop_nm;      /* end-stop torque on the bit */
	double wob_n;            /* F2 */
	double tob_nm;           /* tau_b */
	double carriage_m;       /* carriage position (steps mode), from its zero */
	double rock_m;           /* rock-face position */
	double depth_m;          /* drilled since reset */
	bool stop_contact;       /* end stop pressing on the bit */
	uint64_t stop_contacts;  /* contacts begun since reset */
	uint64_t events;         /* mode changes located since reset */
};

struct plant_output {
	struct plant_truth truth;
	struct plant_loadcell_sample loadcell;
	struct plant_servo_sample servo;
	struct plant_gyro_sample gyro;
	bool loadcell_fresh, servo_fresh, gyro_fresh; /* sampled during the call */
};

/* Everything the model keeps. Read it through the functions below. */
struct plant {
	struct plant_params p;
	/* derived constants */
	double h_s;            /* integrator step */
	double step_m;         /* carriage travel per microstep */
	double pen_per_rad;    /* penetration / 2π: m per (N · rad) */
	/* state */
	double y[PLANT_NY];
	double rock0_m;        /* rock face at reset (depth reference) */
	uint64_t n;            /* steps taken since reset */
	bool touching;         /* |windup| beyond the stop after the last step */
	uint64_t stop_contacts, events;
	/* FSAL cache: derivative at y for last_in, reused as the next k1 */
	double dy[PLANT_NY];
	bool dy_valid;
	struct plant_input last_in;
	struct plant_sensor_set sensors;
};

/* Copies and checks the parameters (plant_params_check), then
 * plant_reset(). 0, or -1 with err set. */
int plant_init(struct plant *pl, const struct plant_params *p, char err[PLANT_ERR_MAX]);

/* At rest: everything still, windup 0, rock face at axial.rock_face_m, time
 * 0, contacts 0, sensor noise restarted from the seed. */
void plant_reset(struct plant *pl);

/* The steady drilling equilibrium at bit speed omega_rad_s and WOB wob_n:
 * omega1 = omega2 = omega, windup = tau_b/k_t (through the stop if beyond
 * it); in the steps mode the rock face is put wob_n/k_ax ahead of the
 * carriage at carriage_steps. Time, counters and noise as plant_reset(). */
void plant_reset_equilibrium(struct plant *pl, double omega_rad_s, double wob_n,
			     int64_t carriage_steps);

/* Advances one integrator step with input *in; fills *out (may be NULL). */
void plant_step(struct plant *pl, const struct plant_input *in, struct plant_output *out);

/* nsteps steps with the same input; out holds the latest values, fresh
 * flags set if a sample was taken during any of the steps. */
void plant_run(struct plant *pl, const struct plant_input *in, uint32_t nsteps,
	       struct plant_output *out);

/* Integrator steps in period_s, or -1 when period_s is not a whole multiple
 * of the step (within 1e-6). */
long plant_steps_per(const struct plant *pl, double period_s);

/* The state vector (enum plant_y order) and its replacement (tests,
 * perturbations); set_state invalidates the cached derivative. */
void plant_get_state(const struct plant *pl, double y[PLANT_NY]);
void plant_set_state(struct plant *pl, const double y[PLANT_NY]);

/* The true state and forces now, for input *in (as plant_step fills). */
void plant_truth(const struct plant *pl, const struct plant_input *in, struct plant_truth *t);

/* Current model time, s. */
double plant_time_s(const struct plant *pl);

#endif
