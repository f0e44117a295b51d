/*
 * ctl_testlib.h - helpers for the control library's tests: default
 * parameters from the schema, and a minimal test-double rig that closes the
 * loop around a controller (it is not the plant model of tools/rigsim, only
 * what the tests need to exercise the controller deterministically).
 *
 * The rig: the servo follows the top-speed command exactly (or with a lag),
 * the carriage integrates the feed command, WOB = k_ax (pos - rock) when
 * positive, the rock face advances with depth-per-revolution proportional to
 * WOB, TOB = tob_per_n * WOB; the down-hole sensor samples every
 * sensor_div steps (omega2 = omega1 + an optional test function).
 * Every channel is fresh unless a test says otherwise.
 */
#ifndef RTRIG_TESTS_RTLOOP_CTL_TESTLIB_H
#define RTRIG_TESTS_RTLOOP_CTL_TESTLIB_H

#include <stdbool.h>
#include <stdint.h>

#include "rtloop/ctl_controller.h"
#include "rtloop/ctl_params.h"

/* |got - want| <= tol (or got == want), else a cmocka failure at the
 * caller's line. cmocka 1.1.5 (Debian 12) has no assert_double_equal; newer
 * ones have the same macro with the same meaning. */
void ct_assert_near(double got, double want, double tol, const char *expr, const char *file,
		    int line);
#ifndef assert_double_equal
#define assert_double_equal(a, b, eps)                                                       \
	ct_assert_near((double)(a), (double)(b), (double)(eps), #a, __FILE__, __LINE__)
#endif

/* Schema defaults (asserts that cfg_defaults() and ctl_params_check() pass). */
void ct_params_default(struct ctl_params *p);

struct ct_rig;
typedef void (*ct_downhole_fn)(struct ct_rig *r, double t_s, double *omega2, double *domega2);

struct ct_rig {
	struct ctl_controller *c;
	struct ctl_params p;
	struct ctl_inputs in;
	struct ctl_outputs out;
	long k;            /* steps taken */
	int64_t t0_ns;
	/* plant */
	double omega1_rad_s;
	double servo_tau_s;  /* 0: exact tracking */
	double pos_m;
	double rock_m;       /* rock face position */
	double k_ax_n_m;
	double depth_per_rev_per_n; /* m per revolution per N of WOB */
	double tob_per_n;    /* N*m per N */
	bool frozen_wob;     /* load cell reads wob_frozen_n whatever the plant does */
	double wob_frozen_n;
	int sensor_div;      /* steps per down-hole sample */
	uint32_t count;
	double omega2_rad_s, domega2_rad_s2;
	ct_downhole_fn downhole; /* NULL: omega2 = omega1, domega2 = 0 */
	double wob_n, tob_nm;
};

/* Creates the controller for p (asserts success) and a rig at rest with the
 * bit rock_gap_m above the rock. */
void ct_rig_init(struct ct_rig *r, const struct ctl_params *p, double rock_gap_m);
void ct_rig_free(struct ct_rig *r);
/* One step with the given requests (may be NULL, 0). */
void ct_rig_step_req(struct ct_rig *r, struct ctl_request *req, size_t n);
void ct_rig_step(struct ct_rig *r);
void ct_rig_run(struct ct_rig *r, double seconds);
/* One step with one request; returns its verdict. */
enum ctl_refusal ct_rig_request(struct ct_rig *r, struct ctl_request req);
enum ctl_refusal ct_rig_mode(struct ct_rig *r, enum ctl_mode m);
double ct_rig_time_s(const struct ct_rig *r);

#endif
