/*
 * plant_params.c - the plant's INI schema tables, their defaults (PHYSICS.md)
 * and the cross-key checks (see plant_params.h).
 *
 * Invariants
 *  - One table per section, offsets into that section's struct; the default
 *    strings are the single source of the default values.
 *  - Every range excludes values for which the model is undefined (zero
 *    inertia, non-positive step, b <= -1 where the law diverges at zero speed).
 */
#include <math.h>
#include <stdio.h>

#include "tools/rigsim/plant_params.h"

#define KEY(sec, strct, name, fld, typ, lo, hi, dflt, un, help)                                    \
	{                                                                                          \
		.section = (sec), .key = (name), .type = (typ), .offset = offsetof(strct, fld),    \
		.min = (lo), .max = (hi), .def = (dflt), .unit = (un), .doc = (help)               \
	}
#define DBL(sec, strct, name, fld, lo, hi, dflt, un, help)                                         \
	KEY(sec, strct, name, fld, CFG_DOUBLE, lo, hi, dflt, un, help)

static const struct cfg_key rig_keys[] = {
	DBL("rig", struct plant_rig, "k_t_nm_per_rad", k_t_nm_rad, 1e-6, 1e6, "0.1772", "N·m/rad",
	    "torsional stiffness of the spring (paper Table 1, bench)"),
	DBL("rig", struct plant_rig, "c2_nm_s_per_rad", c2_nms_rad, 0.0, 1e3, "0.001", "N·m·s/rad",
	    "torsional damping (assumption; identify by a free-decay test)"),
	DBL("rig", struct plant_rig, "j2_kg_m2", j2_kg_m2, 1e-6, 1e6, "0.011", "kg·m²",
	    "bit-side inertia (as built, paper 6.1)"),
	DBL("rig", struct plant_rig, "stop_windup_rad", stop_windup_rad, 0.01, 100.0,
	    "2.0943951023931953", "rad", "windup |theta1 - theta2| where the housing's end stop engages (120°)"),
	DBL("rig", struct plant_rig, "stop_k_nm_per_rad", stop_k_nm_rad, 0.0, 1e6, "1000", "N·m/rad",
	    "end-stop contact stiffness (assumption: very stiff, ~5600 k_t)"),
	DBL("rig", struct plant_rig, "stop_c_nm_s_per_rad", stop_c_nms_rad, 0.0, 1e4, "0.3", "N·m·s/rad",
	    "end-stop contact damping (assumption: damping ratio 0.045, restitution 0.87 with J2 = 0.011)"),
};

static const struct cfg_key rock_keys[] = {
	DBL("rock", struct plant_rock, "mu", mu, 0.0, 100.0, "0.07", "N·m/(N^a·RPM^b)",
	    "rock-bit law coefficient (the paper's mu or gamma)"),
	DBL("rock", struct plant_rock, "a", a, 0.0, 3.0, "0.6", "", "WOB exponent of the rock-bit law"),
	DBL("rock", struct plant_rock, "b", b, -0.99, 2.0, "-0.49", "",
	    "speed exponent of the rock-bit law (negative: velocity weakening)"),
	DBL("rock", struct plant_rock, "rpm0", rpm0_rpm, 1e-3, 1e4, "5", "RPM",
	    "smoothing speed of the law near zero speed (assumption)"),
};

static const struct cfg_key topdrive_keys[] = {
	DBL("topdrive", struct plant_topdrive, "lag_s", lag_s, 1e-4, 10.0, "0.020", "s",
	    "time constant of the servo's speed loop (first-order lag)"),
	DBL("topdrive", struct plant_topdrive, "accel_max_rad_s2", accel_max_rad_s2, 1e-3, 1e6, "100",
	    "rad/s²", "acceleration limit of the speed loop (assumption)"),
};

static const char *const axial_modes[] = { "steps", "force", NULL };

static const struct cfg_key axial_keys[] = {
	{ .section = "axial", .key = "mode", .type = CFG_ENUM,
	  .offset = offsetof(struct plant_axial, mode), .def = "steps", .unit = "",
	  .choices = axial_modes,
	  .doc = "steps: WOB from the lead-screw step count and rock contact; "
		 "force: WOB prescribed directly (linear analysis, tests)" },
	DBL("axial", struct plant_axial, "pitch_m", pitch_m, 1e-5, 0.1, "0.002", "m",
	    "lead of the screw per turn"),
	KEY("axial", struct plant_axial, "steps_per_rev", steps_per_rev, CFG_INT, 1, 100000, "200", "",
	    "full steps per motor turn"),
	KEY("axial", struct plant_axial, "microsteps", microsteps, CFG_INT, 1, 1024, "16", "",
	    "microsteps per full step (with the defaults: 0.625 µm per microstep)"),
	DBL("axial", struct plant_axial, "k_ax_n_m", k_ax_n_m, 1.0, 1e10, "1e6", "N/m",
	    "axial stiffness: frame, screw and load cell in series"),
	DBL("axial", struct plant_axial, "rock_face_m", rock_face_m, -1.0, 1.0, "0.001", "m",
	    "rock face from the carriage zero at reset, in the feed direction (assumption)"),
	DBL("axial", struct plant_axial, "penetration_m_rev_n", penetration_m_rev_n, 0.0, 1e-3, "1e-6",
	    "m/(rev·N)", "depth per bit revolution per newton of WOB (0.05 mm/rev at 50 N)"),
};

#define SDBL(name, fld, lo, hi, dflt, un, help) DBL("sensors", struct plant_sensors, name, fld, lo, hi, dflt, un, help)

static const struct cfg_key sensors_keys[] = {
	KEY("sensors", struct plant_sensors, "noise", noise, CFG_BOOL, 0, 0, "true", "",
	    "add the seeded Gaussian noise below (off: quantisation only)"),
	SDBL("loadcell_rate_hz", loadcell_rate_hz, 0.01, 1e6, "1000", "Hz", "load-cell sample rate (WOB, TOB)"),
	SDBL("servo_rate_hz", servo_rate_hz, 0.01, 1e6, "1000", "Hz", "servo speed sample rate (omega1)"),
	SDBL("gyro_rate_hz", gyro_rate_hz, 0.01, 1e6, "100", "Hz",
	     "down-hole gyro sample rate (omega2 and its derivative)"),
	SDBL("wob_sigma_n", wob_sigma_n, 0.0, 1e4, "0.05", "N", "WOB noise, standard deviation (assumption)"),
	SDBL("wob_lsb_n", wob_lsb_n, 0.0, 1e4, "0.01", "N", "WOB quantisation step (0: none)"),
	SDBL("tob_sigma_nm", tob_sigma_nm, 0.0, 1e3, "0.0005", "N·m", "TOB noise, standard deviation (assumption)"),
	SDBL("tob_lsb_nm", tob_lsb_nm, 0.0, 1e3, "0.0001", "N·m", "TOB quantisation step (0: none)"),
	SDBL("omega1_sigma_rad_s", omega1_sigma_rad_s, 0.0, 1e3, "0.005", "rad/s",
	     "servo speed noise, standard deviation (assumption)"),
	SDBL("omega1_lsb_rad_s", omega1_lsb_rad_s, 0.0, 1e3, "0.001", "rad/s", "servo speed quantisation step (0: none)"),
	SDBL("omega2_sigma_rad_s", omega2_sigma_rad_s, 0.0, 1e3, "0.01", "rad/s",
	     "gyro rate noise, standard deviation (assumption)"),
	SDBL("omega2_lsb_rad_s", omega2_lsb_rad_s, 0.0, 1e3, "0.0010653", "rad/s",
	     "gyro quantisation step (16 bits over ±2000 °/s)"),
	SDBL("domega2_sigma_rad_s2", domega2_sigma_rad_s2, 0.0, 1e5, "0.2", "rad/s²",
	     "noise of the sensor's angular acceleration, standard deviation (assumption)"),
	SDBL("domega2_lsb_rad_s2", domega2_lsb_rad_s2, 0.0, 1e5, "0.01", "rad/s²",
	     "quantisation step of the angular acceleration (0: none)"),
};

static const char *const couplings[] = { "spring", "rigid", NULL };
static const char *const starts[] = { "rest", "equilibrium", NULL };

static const struct cfg_key sim_keys[] = {
	DBL("plant", struct plant_sim, "step_s", step_s, 1e-6, 0.01, "0.001", "s",
	    "fixed integrator step (RK4 with end-stop events); sensor periods must be whole multiples"),
	KEY("plant", struct plant_sim, "seed", seed, CFG_INT, 0, 2147483647, "1", "",
	    "seed of the sensor noise (same seed, same noise)"),
	{ .section = "plant", .key = "coupling", .type = CFG_ENUM,
	  .offset = offsetof(struct plant_sim, coupling), .def = "spring", .unit = "",
	  .choices = couplings,
	  .doc = "spring: torsion spring and end stop; rigid: bit locked to the top drive" },
	{ .section = "plant", .key = "start", .type = CFG_ENUM,
	  .offset = offsetof(struct plant_sim, start), .def = "rest", .unit = "",
	  .choices = starts,
	  .doc = "offline start: rest, or equilibrium (drilling steadily at the controller's set points)" },
	DBL("plant", struct plant_sim, "start_kick_rad_s", start_kick_rad_s, -100.0, 100.0, "0", "rad/s",
	    "equilibrium start: perturbation added to the bit speed"),
};

#define NKEYS(t) (sizeof(t) / sizeof((t)[0]))

size_t plant_params_schemas(struct plant_params *p, struct cfg_schema out[PLANT_NSCHEMAS])
{
	out[0] = (struct cfg_schema){ rig_keys, NKEYS(rig_keys), &p->rig };
	out[1] = (struct cfg_schema){ rock_keys, NKEYS(rock_keys), &p->rock };
	out[2] = (struct cfg_schema){ topdrive_keys, NKEYS(topdrive_keys), &p->topdrive };
	out[3] = (struct cfg_schema){ axial_keys, NKEYS(axial_keys), &p->axial };
	out[4] = (struct cfg_schema){ sensors_keys, NKEYS(sensors_keys), &p->sensors };
	out[5] = (struct cfg_schema){ sim_keys, NKEYS(sim_keys), &p->sim };
	return PLANT_NSCHEMAS;
}

double plant_params_step_m(const struct plant_axial *ax)
{
	return ax->pitch_m / ((double)ax->steps_per_rev * (double)ax->microsteps);
}

/* Whole number of integrator steps in one sample period, or 0. */
static long period_steps(double rate_hz, double step_s)
{
	const double n = 1.0 / (rate_hz * step_s);
	const double r = nearbyint(n);
	if (r < 1.0 || fabs(n - r) > 1e-6 * r)
		return 0;
	return (long)r;
}

int plant_params_check(const struct plant_params *p, char err[PLANT_ERR_MAX])
{
	const double h = p->sim.step_s;
	const struct {
		const char *key;
		double hz;
	} rates[] = {
		{ "sensors.loadcell_rate_hz", p->sensors.loadcell_rate_hz },
		{ "sensors.servo_rate_hz", p->sensors.servo_rate_hz },
		{ "sensors.gyro_rate_hz", p->sensors.gyro_rate_hz },
	};
	for (size_t i = 0; i < NKEYS(rates); i++) {
		if (!period_steps(rates[i].hz, h)) {
			snprintf(err, PLANT_ERR_MAX,
				 "%s: period %.9g s is not a whole multiple of plant.step_s = %.9g s",
				 rates[i].key, 1.0 / rates[i].hz, h);
			return -1;
		}
	}
	if (p->topdrive.lag_s < h) {
		snprintf(err, PLANT_ERR_MAX,
			 "topdrive.lag_s: %.9g s is shorter than plant.step_s = %.9g s (unresolved lag)",
			 p->topdrive.lag_s, h);
		return -1;
	}
	const double wc = sqrt((p->rig.stop_k_nm_rad + p->rig.k_t_nm_rad) / p->rig.j2_kg_m2);
	if (p->sim.coupling == PLANT_COUPLING_SPRING && wc * h > 1.0) {
		snprintf(err, PLANT_ERR_MAX,
			 "plant.step_s: %.9g s does not resolve the end-stop contact "
			 "(sqrt((stop_k + k_t)/J2) * step = %.3g, must be <= 1)",
			 h, wc * h);
		return -1;
	}
	return 0;
}

int plant_params_defaults(struct plant_params *p, char err[CFG_ERR_MAX])
{
	struct cfg_schema s[PLANT_NSCHEMAS];
	plant_params_schemas(p, s);
	return cfg_defaults(s, PLANT_NSCHEMAS, err);
}

int plant_params_load(struct plant_params *p, const char *path, const char *const *overrides,
		      size_t nover, char err[CFG_ERR_MAX])
{
	struct cfg_schema s[PLANT_NSCHEMAS];
	plant_params_schemas(p, s);
	if (cfg_load(path, s, PLANT_NSCHEMAS, overrides, nover, err) < 0)
		return -1;
	char perr[PLANT_ERR_MAX];
	if (plant_params_check(p, perr) < 0) {
		snprintf(err, CFG_ERR_MAX, "%s", perr);
		return -1;
	}
	return 0;
}
