/*
 * offline_run.c - the lockstep loop of the offline simulator (see
 * offline.h for the order of one control period).
 *
 * Invariants
 *  - Time is k * period_ns (integers): no drift, identical runs.
 *  - Everything the loop needs is allocated before it starts.
 *  - Scenario events are applied in file order, each at the first control
 *    period at or after its time; a refused event is counted and logged with
 *    its scenario line, never silently dropped.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/ctl_controller.h"
#include "tools/rigsim/offline.h"
#include "tools/rigsim/offline_csv.h"
#include "tools/rigsim/offline_plateaus.h"
#include "tools/rigsim/plant.h"

#define MAX_REQ_PER_PERIOD 64

struct loop {
	const struct offline_config *cfg;
	const struct scn *s;
	const struct offline_opts *o;
	struct offline_result *r;
	struct ctl_controller *ctl;
	struct ctl_request req[MAX_REQ_PER_PERIOD];
	const struct scn_event *req_ev[MAX_REQ_PER_PERIOD];
	struct ctl_params *req_params; /* [MAX_REQ_PER_PERIOD] copies for param events */
	size_t nreq;
	size_t next_ev;
	char *err;
};

static void logf_(struct loop *L, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void logf_(struct loop *L, const char *fmt, ...)
{
	if (!L->o->log)
		return;
	va_list ap;
	va_start(ap, fmt);
	vfprintf(L->o->log, fmt, ap);
	va_end(ap);
}

static void phase_switch(struct loop *L, const char *name, double t_s)
{
	struct offline_result *r = L->r;
	if (r->nphases && r->phases[r->nphases - 1].omega2.n == 0)
		r->nphases--; /* an empty phase (e.g. "start" before a phase at 0) */
	if (r->nphases == OFFLINE_MAX_PHASES) {
		logf_(L, "rigsim: %s: more than %d phases: \"%s\" merged into the last\n",
		      L->s->path, OFFLINE_MAX_PHASES, name);
		return;
	}
	offline_phase_begin(&r->phases[r->nphases++], name, t_s);
}

/* Turns the events due at t_ns into requests (phases switch here). */
static int gather(struct loop *L, int64_t t_ns)
{
	L->nreq = 0;
	while (L->next_ev < L->s->n && L->s->ev[L->next_ev].t_ns <= t_ns &&
	       L->nreq < MAX_REQ_PER_PERIOD) {
		const struct scn_event *e = &L->s->ev[L->next_ev++];
		struct ctl_request q = { .kind = CTL_REQ_NONE };
		switch (e->kind) {
		case SCN_PHASE:
			phase_switch(L, e->text, (double)t_ns * 1e-9);
			continue;
		case SCN_END:
			continue;
		case SCN_MODE:
			q.kind = CTL_REQ_MODE;
			q.mode = e->mode;
			break;
		case SCN_TOP_SPEED:
			q.kind = CTL_REQ_TOP_SPEED;
			q.value = e->value;
			break;
		case SCN_WOB:
			q.kind = CTL_REQ_WOB;
			q.value = e->value;
			break;
		case SCN_FEED:
			q.kind = CTL_REQ_FEED;
			q.value = e->value;
			break;
		case SCN_ESTOP:
			q.kind = CTL_REQ_ESTOP;
			break;
		case SCN_RESET:
			q.kind = CTL_REQ_RESET;
			break;
		case SCN_PARAM: {
			/* The live set plus this change, checked like --set. */
			struct ctl_params *np = &L->req_params[L->nreq];
			*np = *ctl_controller_params(L->ctl);
			struct cfg_schema sch = ctl_params_schema(np);
			const char *ov = e->text;
			char why[CFG_ERR_MAX];
			if (cfg_apply(&sch, 1, &ov, 1, why) < 0) {
				snprintf(L->err, CFG_ERR_MAX, "%.200s:%d: param: %.280s", L->s->path, e->line,
					 why + (strncmp(why, "--set ", 6) ? 0 : 6));
				return -1;
			}
			q.kind = CTL_REQ_PARAMS;
			q.params = np;
			break;
		}
		}
		L->req_ev[L->nreq] = e;
		L->req[L->nreq++] = q;
	}
	return 0;
}

static void verdicts(struct loop *L, int64_t t_ns)
{
	for (size_t i = 0; i < L->nreq; i++) {
		if (L->req[i].result == CTL_OK)
			continue;
		L->r->refused++;
		logf_(L, "rigsim: %s:%d: at %.3f s: %s refused: %s\n", L->s->path, L->req_ev[i]->line,
		      (double)t_ns * 1e-9, scn_kind_name(L->req_ev[i]->kind), L->req[i].reason);
	}
}

int offline_run(const struct offline_config *c, const struct scn *s,
		const struct offline_opts *o, struct offline_result *r, char err[CFG_ERR_MAX])
{
	memset(r, 0, sizeof *r);
	err[0] = '\0';
	struct loop L = { .cfg = c, .s = s, .o = o, .r = r, .err = err };
	int rc = -1;
	struct plant *pl = calloc(1, sizeof *pl);
	L.req_params = calloc(MAX_REQ_PER_PERIOD, sizeof *L.req_params);
	const double period_s = c->ctl.control.period_s;
	const size_t sss_cap = ctl_sss_capacity(c->ctl.safety.sss_window_s, period_s);
	void *sss_mem = malloc(ctl_sss_bytes(sss_cap));
	char *source = o->csv || o->plateaus ? offline_csv_source(s->path, o->config, o->sets,
								  o->nsets, c->plant.sim.seed)
					     : NULL;
	if (!pl || !L.req_params || !sss_mem || ((o->csv || o->plateaus) && !source)) {
		snprintf(err, CFG_ERR_MAX, "out of memory");
		goto out;
	}
	char perr[PLANT_ERR_MAX];
	if (plant_init(pl, &c->plant, perr) < 0) {
		snprintf(err, CFG_ERR_MAX, "plant: %s", perr);
		goto out;
	}
	const long steps = plant_steps_per(pl, period_s);
	if (steps < 1) {
		snprintf(err, CFG_ERR_MAX,
			 "control.period_s = %g s is not a whole multiple of plant.step_s = %g s",
			 period_s, c->plant.sim.step_s);
		goto out;
	}
	const char *why = NULL;
	L.ctl = ctl_controller_new(&c->ctl, &why);
	if (!L.ctl) {
		snprintf(err, CFG_ERR_MAX, "controller: %s", why);
		goto out;
	}
	struct ctl_sss sss;
	ctl_sss_init(&sss, sss_cap, sss_mem, c->ctl.safety.sss_window_s);

	const int64_t period_ns = llround(period_s * 1e9);
	const uint64_t nperiods = (uint64_t)(s->end_ns / period_ns);
	const double step_m = plant_params_step_m(&c->plant.axial);
	const bool force_mode = c->plant.axial.mode == PLANT_AXIAL_FORCE;
	struct plant_input in = { 0 };
	struct plant_output po;
	memset(&po, 0, sizeof po);
	plant_truth(pl, &in, &po.truth);
	struct ctl_outputs co;
	double pos_cmd_m = 0;
	uint32_t trips_seen = 0;
	uint64_t contacts_seen = 0;
	if (c->plant.sim.start == PLANT_START_EQUILIBRIUM) {
		/* drilling steadily at the set points, the rock face where the
		 * axial config puts it, then the perturbation */
		const double w = c->ctl.control.omega_setpoint_rad_s;
		const double f = c->ctl.control.wob_setpoint_n;
		in.carriage_steps = llround((c->plant.axial.rock_face_m + f / c->plant.axial.k_ax_n_m) /
					    step_m);
		pos_cmd_m = (double)in.carriage_steps * step_m;
		in.omega1_cmd_rad_s = w;
		in.wob_cmd_n = f;
		plant_reset_equilibrium(pl, w, f, in.carriage_steps);
		double y[PLANT_NY];
		plant_get_state(pl, y);
		y[PLANT_Y_OMEGA2] += c->plant.sim.start_kick_rad_s;
		plant_set_state(pl, y);
		plant_truth(pl, &in, &po.truth);
		/* the sensors have been reading this state (the rig was drilling):
		 * the controller's first step sees it, not the zeros of a rig at
		 * rest, which its delay lines would take as the history */
		po.servo.omega1_rad_s = po.truth.omega1_rad_s;
		po.gyro.omega2_rad_s = po.truth.omega2_rad_s;
		po.gyro.domega2_rad_s2 = po.truth.domega2_rad_s2;
		po.loadcell.wob_n = po.truth.wob_n;
		po.loadcell.tob_nm = po.truth.tob_nm;
	}
	phase_switch(&L, "start", 0.0);
	if (o->csv && offline_csv_header(o->csv, source) < 0)
		goto write_error;

	for (uint64_t k = 0; k < nperiods; k++) {
		const int64_t t_ns = (int64_t)k * period_ns;
		if (gather(&L, t_ns) < 0)
			goto out;
		struct ctl_inputs ci = {
			.t_ns = t_ns,
			.omega1_rad_s = po.servo.omega1_rad_s,
			.omega2_rad_s = po.gyro.omega2_rad_s,
			.domega2_rad_s2 = po.gyro.domega2_rad_s2,
			.omega2_count = (uint32_t)pl->sensors.ngyro,
			.wob_n = po.loadcell.wob_n,
			.tob_nm = po.loadcell.tob_nm,
			/* with a prescribed force the carriage is not modelled: the
			 * controller sees it mid-travel */
			.pos_m = force_mode ? 0.5 * (c->ctl.safety.pos_min_m + c->ctl.safety.pos_max_m)
					    : (double)in.carriage_steps * step_m,
			.requests = L.req,
			.n_requests = L.nreq,
		};
		ctl_controller_step(L.ctl, &ci, &co);
		verdicts(&L, t_ns);
		if (co.trips != trips_seen) {
			r->trips += co.trips - trips_seen;
			r->phases[r->nphases - 1].trips += co.trips - trips_seen;
			trips_seen = co.trips;
			logf_(&L, "rigsim: at %.3f s: trip: %s\n", (double)t_ns * 1e-9, co.cause_text);
		}
		const struct offline_sample smp = {
			.t_ns = t_ns,
			.omega2_rad_s = po.truth.omega2_rad_s,
			.wob_n = po.truth.wob_n,
			.tob_nm = po.truth.tob_nm,
			.windup_rad = po.truth.windup_rad,
		};
		struct offline_phase *ph = &r->phases[r->nphases - 1];
		offline_phase_add(ph, &sss, &smp, period_s);
		ph->stop_contacts += po.truth.stop_contacts - contacts_seen;
		contacts_seen = po.truth.stop_contacts;
		if (o->csv && k % (o->decimate ? o->decimate : 1) == 0) {
			struct offline_csv_row row = { (double)t_ns * 1e-9, &po.truth, &po, &co,
						       ph->name };
			if (offline_csv_row(o->csv, &row) < 0)
				goto write_error;
		}
		/* commands to the plant for the next period */
		in.omega1_cmd_rad_s = co.omega_cmd_rad_s;
		pos_cmd_m += co.feed_m_s * period_s;
		in.carriage_steps = llround(pos_cmd_m / step_m);
		in.wob_cmd_n = force_mode && isfinite(co.wob_ref_delayed_n) ? co.wob_ref_delayed_n : 0;
		plant_run(pl, &in, (uint32_t)steps, &po);
		r->periods++;
	}
	if (r->nphases > 1 && r->phases[r->nphases - 1].omega2.n == 0)
		r->nphases--;
	r->sim_s = (double)nperiods * period_s;
	size_t nplat = 0;
	const struct ctl_plateau *plat = ctl_controller_sweep_table(L.ctl, &nplat);
	r->plateaus = (uint32_t)nplat;
	if (o->plateaus &&
	    plateaus_write_csv(o->plateaus, plat, nplat, source,
			       c->plant.sim.coupling == PLANT_COUPLING_RIGID ? "rigid" : "spring") < 0)
		goto write_error;
	rc = 0;
	goto out;
write_error:
	snprintf(err, CFG_ERR_MAX, "CSV output: write failed: %s", strerror(errno));
out:
	ctl_controller_free(L.ctl);
	free(source);
	free(sss_mem);
	free(L.req_params);
	free(pl);
	return rc;
}
