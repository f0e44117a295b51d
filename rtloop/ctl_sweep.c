/*
 * ctl_sweep.c - identification staircase and plateau statistics (see
 * ctl_sweep.h).
 */
#include <math.h>
#include <string.h>

#include "rtloop/ctl_sweep.h"

void ctl_welford_reset(struct ctl_welford *w)
{
	*w = (struct ctl_welford){ 0 };
}

void ctl_welford_add(struct ctl_welford *w, double x)
{
	w->n++;
	double d = x - w->mean;
	w->mean += d / (double)w->n;
	w->m2 += d * (x - w->mean);
}

double ctl_welford_std(const struct ctl_welford *w)
{
	return w->n > 1 ? sqrt(w->m2 / (double)(w->n - 1)) : 0;
}

double ctl_sweep_level(double first, double last, int steps, int i)
{
	return steps <= 1 ? first : first + (last - first) * (double)i / (double)(steps - 1);
}

size_t ctl_sweep_bytes(void)
{
	return CTL_SWEEP_MAX_PLATEAUS * sizeof(struct ctl_plateau);
}

void ctl_sweep_init(struct ctl_sweep *s, void *mem)
{
	memset(s, 0, sizeof *s);
	s->table = mem;
	s->phase = CTL_SWEEP_OFF;
}

void ctl_sweep_start(struct ctl_sweep *s, const struct ctl_control_params *c, int64_t t_ns)
{
	size_t n = ctl_params_sweep_plateaus(c);
	if (n > CTL_SWEEP_MAX_PLATEAUS)
		n = CTL_SWEEP_MAX_PLATEAUS; /* ctl_params_check() refuses this */
	bool feed = c->sweep_axial == CTL_SWEEP_AXIAL_FEED;
	int nomega = c->sweep_omega_steps;
	int naxial = feed ? c->sweep_feed_steps : c->sweep_wob_steps;
	for (size_t i = 0; i < n; i++) {
		int a = (int)(i / (size_t)nomega), o = (int)(i % (size_t)nomega);
		struct ctl_plateau *r = &s->table[i];
		*r = (struct ctl_plateau){
			.index = (uint32_t)i,
			.axial = c->sweep_axial,
			.omega_sp_rad_s = ctl_sweep_level(c->sweep_omega_first_rad_s,
							  c->sweep_omega_last_rad_s, nomega, o),
		};
		if (feed)
			r->feed_sp_m_s = ctl_sweep_level(c->sweep_feed_first_m_s,
							 c->sweep_feed_last_m_s, naxial, a);
		else
			r->wob_sp_n = ctl_sweep_level(c->sweep_wob_first_n, c->sweep_wob_last_n,
						      naxial, a);
	}
	s->n = n;
	s->idx = 0;
	s->settle_s = c->sweep_settle_s;
	s->record_s = c->sweep_record_s;
	s->phase = n ? CTL_SWEEP_RAMP : CTL_SWEEP_DONE;
	s->t_phase_ns = t_ns;
}

bool ctl_sweep_running(const struct ctl_sweep *s)
{
	return s->phase == CTL_SWEEP_RAMP || s->phase == CTL_SWEEP_SETTLE ||
	       s->phase == CTL_SWEEP_RECORD;
}

static const struct ctl_plateau *current(const struct ctl_sweep *s)
{
	return &s->table[s->idx < s->n ? s->idx : (s->n ? s->n - 1 : 0)];
}

double ctl_sweep_omega(const struct ctl_sweep *s)
{
	return s->n ? current(s)->omega_sp_rad_s : 0;
}

int ctl_sweep_axial(const struct ctl_sweep *s)
{
	return s->n ? current(s)->axial : CTL_SWEEP_AXIAL_WOB;
}

double ctl_sweep_axial_sp(const struct ctl_sweep *s)
{
	if (!s->n)
		return 0;
	const struct ctl_plateau *r = current(s);
	return r->axial == CTL_SWEEP_AXIAL_FEED ? r->feed_sp_m_s : r->wob_sp_n;
}

static double secs_since(int64_t t_ns, int64_t since_ns)
{
	return (double)(t_ns - since_ns) * 1e-9;
}

static void finish_plateau(struct ctl_sweep *s, int64_t t_ns)
{
	struct ctl_plateau *r = &s->table[s->idx];
	r->t_end_ns = t_ns;
	r->omega2_mean_rad_s = s->w_omega2.mean;
	r->omega2_std_rad_s = ctl_welford_std(&s->w_omega2);
	r->n_omega2 = s->w_omega2.n;
	r->omega1_mean_rad_s = s->w_omega1.mean;
	r->omega1_std_rad_s = ctl_welford_std(&s->w_omega1);
	r->n_omega1 = s->w_omega1.n;
	r->wob_mean_n = s->w_wob.mean;
	r->wob_std_n = ctl_welford_std(&s->w_wob);
	r->tob_mean_nm = s->w_tob.mean;
	r->tob_std_nm = ctl_welford_std(&s->w_tob);
	r->n_load = s->w_wob.n;
	r->complete = true;
	s->idx++;
	s->phase = s->idx < s->n ? CTL_SWEEP_RAMP : CTL_SWEEP_DONE;
	s->t_phase_ns = t_ns;
}

void ctl_sweep_step(struct ctl_sweep *s, int64_t t_ns, const struct ctl_sweep_sample *in)
{
	switch (s->phase) {
	case CTL_SWEEP_RAMP:
		if (in->at_target) {
			s->phase = CTL_SWEEP_SETTLE;
			s->t_phase_ns = t_ns;
		} else {
			break;
		}
		/* fall through: a zero settling time records from this step */
		__attribute__((fallthrough));
	case CTL_SWEEP_SETTLE:
		if (secs_since(t_ns, s->t_phase_ns) < s->settle_s)
			break;
		s->phase = CTL_SWEEP_RECORD;
		s->t_phase_ns = t_ns;
		s->table[s->idx].t_begin_ns = t_ns;
		ctl_welford_reset(&s->w_omega2);
		ctl_welford_reset(&s->w_omega1);
		ctl_welford_reset(&s->w_wob);
		ctl_welford_reset(&s->w_tob);
		__attribute__((fallthrough));
	case CTL_SWEEP_RECORD:
		if (secs_since(t_ns, s->t_phase_ns) >= s->record_s) {
			finish_plateau(s, t_ns);
			break;
		}
		if (in->omega2_new)
			ctl_welford_add(&s->w_omega2, in->omega2_rad_s);
		if (in->omega1_valid)
			ctl_welford_add(&s->w_omega1, in->omega1_rad_s);
		if (in->load_valid) {
			ctl_welford_add(&s->w_wob, in->wob_n);
			ctl_welford_add(&s->w_tob, in->tob_nm);
		}
		break;
	case CTL_SWEEP_OFF:
	case CTL_SWEEP_DONE:
	case CTL_SWEEP_ABORTED:
		break;
	}
}

void ctl_sweep_abort(struct ctl_sweep *s)
{
	if (ctl_sweep_running(s))
		s->phase = CTL_SWEEP_ABORTED;
}
