/*
 * ctl_tripseq.c - back-off then stop (see ctl_tripseq.h).
 */
#include "rtloop/ctl_ramp.h"
#include "rtloop/ctl_tripseq.h"

void ctl_tripseq_init(struct ctl_tripseq *s)
{
	*s = (struct ctl_tripseq){ .phase = CTL_SEQ_NONE };
}

void ctl_tripseq_start(struct ctl_tripseq *s, int64_t t_ns, double pos_m, bool pos_valid)
{
	*s = (struct ctl_tripseq){
		.phase = CTL_SEQ_BACKOFF,
		.t_start_ns = t_ns,
		.pos0_m = pos_m,
		.pos0_valid = pos_valid,
	};
}

double ctl_tripseq_retracted(const struct ctl_tripseq *s, const struct ctl_seq_in *in)
{
	if (s->pos0_valid && in->pos_valid)
		return s->pos0_m - in->pos_m;
	return s->retracted_m;
}

static bool backoff_over(const struct ctl_tripseq *s, const struct ctl_params *p,
			 const struct ctl_seq_in *in)
{
	const struct ctl_safety_params *sp = &p->safety;
	if (ctl_tripseq_retracted(s, in) >= sp->backoff_distance_m)
		return true;
	if (sp->backoff_on_unload && in->wob_valid && in->wob_n <= sp->backoff_unload_n)
		return true;
	if (in->limit_upper && in->pos_valid)
		return true;
	if (in->pos_valid && in->pos_m <= sp->pos_min_m)
		return true;
	return (double)(in->t_ns - s->t_start_ns) * 1e-9 >= sp->backoff_timeout_s;
}

void ctl_tripseq_step(struct ctl_tripseq *s, const struct ctl_params *p, const struct ctl_seq_in *in,
		      double *feed_m_s, double *omega_rad_s)
{
	double dv = p->control.feed_accel_max_m_s2 * in->dt_s;
	if (s->phase == CTL_SEQ_BACKOFF && backoff_over(s, p, in))
		s->phase = CTL_SEQ_STOP;

	switch (s->phase) {
	case CTL_SEQ_BACKOFF:
		*feed_m_s = ctl_slew(in->feed_prev_m_s, -p->safety.backoff_speed_m_s, dv);
		*omega_rad_s = in->omega_prev_rad_s;
		s->retracted_m -= *feed_m_s * in->dt_s;
		return;
	case CTL_SEQ_STOP:
		*feed_m_s = ctl_slew(in->feed_prev_m_s, 0, dv);
		*omega_rad_s = ctl_slew(in->omega_prev_rad_s, 0, p->safety.stop_ramp_rad_s2 * in->dt_s);
		s->retracted_m -= *feed_m_s * in->dt_s;
		if (*feed_m_s == 0 && *omega_rad_s == 0)
			s->phase = CTL_SEQ_DONE;
		return;
	case CTL_SEQ_DONE:
	case CTL_SEQ_NONE:
		break;
	}
	*feed_m_s = 0;
	*omega_rad_s = 0;
}
