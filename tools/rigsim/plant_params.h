/*
 * plant_params.h - every parameter of the rig's plant model, one struct per
 * INI section, and the schema tables (rtloop/cfg.h) that load them.
 *
 * Sections (config/sim.ini documents each key with unit, default, range):
 *   [rig]       torsional mechanics: spring k_t, damping c2, bit inertia J2,
 *               the housing's 120° end stop on the windup
 *   [rock]      rock-bit law tau_b = sign(w2) mu F2^a |RPM2|^b (1 - e^(-|RPM2|/RPM0))
 *   [topdrive]  servo speed loop: first-order lag and acceleration limit
 *   [axial]     lead screw, axial stiffness, rock face, penetration, axial mode
 *   [sensors]   sample rates, noise and quantisation of every sensor channel
 *   [plant]     integrator step, noise seed, coupling (spring or rigid)
 *
 * Invariants
 *  - SI units in every field (suffix names the unit); the only exception is
 *    the rock-bit law, defined by its fit in N, RPM and N·m: mu, a, b and
 *    rpm0_rpm keep the paper's units at that boundary.
 *  - Defaults are PHYSICS.md's "defaults for the emulated rig"; values that
 *    PHYSICS.md leaves open (end-stop stiffness and damping, acceleration
 *    limit, sensor noise and LSBs, rock-face position) are stated as
 *    assumptions in the tables' docs.
 *  - Enumerated keys are stored as int (the cfg loader writes an index).
 *  - Ranges in the tables are what the model accepts; plant_params_check()
 *    adds the checks that involve more than one key.
 */
#ifndef RTRIG_RIGSIM_PLANT_PARAMS_H
#define RTRIG_RIGSIM_PLANT_PARAMS_H

#include <stdbool.h>
#include <stddef.h>

#include "rtloop/cfg.h"

enum plant_start {
	PLANT_START_REST = 0,        /* everything still, off bottom */
	PLANT_START_EQUILIBRIUM = 1, /* drilling steadily at the controller's set points */
};

enum plant_coupling {
	PLANT_COUPLING_SPRING = 0, /* torsion spring between top drive and bit */
	PLANT_COUPLING_RIGID = 1,  /* bit locked to the top drive (identification) */
};

enum plant_axial_mode {
	PLANT_AXIAL_STEPS = 0, /* F2 from the lead-screw step count and contact */
	PLANT_AXIAL_FORCE = 1, /* F2 prescribed by the input (linear analysis, tests) */
};

struct plant_rig { /* [rig] */
	double k_t_nm_rad;      /* torsional stiffness of the spring */
	double c2_nms_rad;      /* torsional damping */
	double j2_kg_m2;        /* bit-side inertia */
	double stop_windup_rad; /* |theta1 - theta2| where the end stop engages */
	double stop_k_nm_rad;   /* end-stop contact stiffness */
	double stop_c_nms_rad;  /* end-stop contact damping */
};

struct plant_rock { /* [rock] */
	double mu;       /* N·m / (N^a · RPM^b) */
	double a;        /* WOB exponent */
	double b;        /* speed exponent (negative: velocity weakening) */
	double rpm0_rpm; /* smoothing speed near zero */
};

struct plant_topdrive { /* [topdrive] */
	double lag_s;            /* time constant of the speed loop */
	double accel_max_rad_s2; /* acceleration limit */
};

struct plant_axial { /* [axial] */
	int mode;                   /* enum plant_axial_mode */
	double pitch_m;             /* lead of the screw per turn */
	int steps_per_rev;          /* full steps per motor turn */
	int microsteps;             /* microsteps per full step */
	double k_ax_n_m;            /* frame, screw and load cell in series */
	double rock_face_m;         /* rock face from the carriage zero, at reset */
	double penetration_m_rev_n; /* depth per revolution per newton of WOB */
};

struct plant_sensors { /* [sensors] */
	bool noise;                 /* false: quantisation only */
	double loadcell_rate_hz;    /* WOB and TOB */
	double servo_rate_hz;       /* omega1 */
	double gyro_rate_hz;        /* omega2 and its derivative */
	double wob_sigma_n, wob_lsb_n;
	double tob_sigma_nm, tob_lsb_nm;
	double omega1_sigma_rad_s, omega1_lsb_rad_s;
	double omega2_sigma_rad_s, omega2_lsb_rad_s;
	double domega2_sigma_rad_s2, domega2_lsb_rad_s2;
};

struct plant_sim { /* [plant] */
	double step_s; /* fixed integrator step */
	int seed;      /* sensor noise seed */
	int coupling;  /* enum plant_coupling */
	int start;     /* enum plant_start: how the offline simulator starts */
	double start_kick_rad_s; /* equilibrium start: added to the bit speed */
};

struct plant_params {
	struct plant_rig rig;
	struct plant_rock rock;
	struct plant_topdrive topdrive;
	struct plant_axial axial;
	struct plant_sensors sensors;
	struct plant_sim sim;
};

#define PLANT_NSCHEMAS 6
#define PLANT_ERR_MAX 256

/* Fills out[0..PLANT_NSCHEMAS) with the six sections' tables, each aimed at
 * its part of *p. Returns PLANT_NSCHEMAS. Programs append these to the
 * schemas of their other modules and pass them all to cfg_load(). */
size_t plant_params_schemas(struct plant_params *p, struct cfg_schema out[PLANT_NSCHEMAS]);

/* Cross-key checks after loading: sensor periods whole multiples of the
 * step, end stop beyond zero windup, and so on. 0, or -1 with err set. */
int plant_params_check(const struct plant_params *p, char err[PLANT_ERR_MAX]);

/* PHYSICS.md's defaults (through the schema tables). 0 or -1 with err. */
int plant_params_defaults(struct plant_params *p, char err[CFG_ERR_MAX]);

/* Loads only the plant's sections from path (NULL: defaults) with
 * "section.key=value" overrides, then plant_params_check(). 0 or -1. */
int plant_params_load(struct plant_params *p, const char *path, const char *const *overrides,
		      size_t nover, char err[CFG_ERR_MAX]);

/* Carriage travel per microstep: pitch / (steps_per_rev * microsteps). */
double plant_params_step_m(const struct plant_axial *ax);

#endif
