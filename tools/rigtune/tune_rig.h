/*
 * tune_rig.h - the rig's feedback loop as a transfer function:
 *
 *     L(s) = K_c(s) G_p(s) G_s(s) G_a(s)
 *     K_c(s) = K (s + zc)                                    N/(rad/s)
 *     G_p(s) = -a1 s / (J2 s^2 + (a2_SI + c2) s + k)         (rad/s)/N
 *     G_s(s) = ZOH_T(s) e^(-(t_d + t_smp) s)                 measurement path
 *     G_a(s) = T_wob(s) e^(-t_a s)                           force path
 *
 * T_wob is the WOB loop closed: the PI feed velocity v = kp e + ki/s e
 * (e = F_ref - F) drives the carriage into the axial stiffness, dF/dt =
 * k_ax v, so
 *     T_wob(s) = k_ax (kp s + ki) / (s^2 + k_ax kp s + k_ax ki)
 * (with ki = 0 the common factor s cancels: k_ax kp / (s + k_ax kp)). In the
 * plant's axial "force" mode the WOB is prescribed and T_wob = 1.
 *
 * t_smp is the first-order equivalent of the sample-and-holds the
 * emulator adds: half the gyro's sample period and half the control
 * period. Quantisation (telemetry.*_quant) is a nonlinearity the linear
 * loop leaves out; rigtune reports its step instead.
 *
 * Loop sign: negative feedback, 1 + L = 0 (tune_nyquist.h); with the
 * controller's dF1 = K_c (omega1 - omega2,meas) and omega1 constant the
 * feedback path is -K_c, which this convention carries.
 *
 * Invariants
 *  - Everything SI; K in N s^2/rad, zc in 1/s.
 *  - The tf's delay_s[0] is the measurement path, delay_s[1] the force
 *    path (their Padé approximants are built separately, as the paper does).
 */
#ifndef RTRIG_RIGTUNE_TUNE_RIG_H
#define RTRIG_RIGTUNE_TUNE_RIG_H

#include <stdbool.h>

#include "rtloop/ctl_params.h"
#include "tools/rigsim/plant_linear.h"
#include "tools/rigsim/plant_params.h"
#include "tools/rigtune/tune_tf.h"

struct tune_rig {
	struct plant_linear lin; /* torsional plant at the operating point */
	bool wob_loop;           /* the WOB PI closes the force loop */
	double k_ax_n_m;
	double wob_kp_m_s_per_n, wob_ki_m_s2_per_n;
	double hold_s;           /* telemetry hold T (0: off) */
	double t_d_s;            /* telemetry delay */
	double t_smp_s;          /* sampling equivalent delay */
	double t_a_s;            /* force path delay */
	double omega2_lsb_rad_s; /* telemetry quantisation step (0: off) */
	double domega2_lsb_rad_s2;
	double k_n_s2_per_rad; /* the configured design */
	double zc_per_s;
};

/* Builds the rig loop at (wob_n, rpm) from loaded parameters. 0, or -1 with
 * err (off bottom, zero speed, WOB loop without gains). */
int tune_rig_from_params(const struct plant_params *pp, const struct ctl_params *cp, double wob_n,
			 double rpm, struct tune_rig *rig, char err[TUNE_ERR_MAX]);

/* Re-linearises rig at another operating point, all else kept. 0 or -1. */
int tune_rig_move(struct tune_rig *rig, const struct plant_params *pp, double wob_n, double rpm,
		  char err[TUNE_ERR_MAX]);

/* T_wob(s). */
int tune_rig_wob_closed(const struct tune_rig *rig, struct tune_poly *num, struct tune_poly *den,
			char err[TUNE_ERR_MAX]);

/* G = G_p G_s G_a: the loop without the controller. 0 or -1 with err. */
int tune_rig_plant_tf(const struct tune_rig *rig, struct tune_tf *g, char err[TUNE_ERR_MAX]);

/* The default search window for K and zc: K within +-K_ref/2 with
 * K_ref = J2/|a1| (the gain that cancels the inertia in the undelayed
 * loop), zc within +-10 w_n (w_n = sqrt(k/J2)). */
void tune_rig_window(const struct tune_rig *rig, double *k_min, double *k_max, double *zc_min,
		     double *zc_max);

/* out = K (s + zc) g. 0, or -1 on degree overflow. */
int tune_kc_apply(const struct tune_tf *g, double k, double zc, struct tune_tf *out);

#endif
