/*
 * ctl_sss.c - stick-slip severity from two sliding windows (see ctl_sss.h).
 */
#include <math.h>

#include "rtloop/ctl_sss.h"

size_t ctl_sss_capacity(double window_s, double period_s)
{
	return (size_t)ceil(window_s / period_s) + 2;
}

size_t ctl_sss_bytes(size_t cap)
{
	return 2 * ctl_window_bytes(cap);
}

void ctl_sss_init(struct ctl_sss *s, size_t cap, void *mem, double window_s)
{
	unsigned char *m = mem;
	ctl_window_init(&s->omega2, cap, m, window_s);
	ctl_window_init(&s->tob, cap, m + ctl_window_bytes(cap), window_s);
}

void ctl_sss_set_window(struct ctl_sss *s, double window_s)
{
	ctl_window_set(&s->omega2, window_s);
	ctl_window_set(&s->tob, window_s);
}

void ctl_sss_push_omega2(struct ctl_sss *s, int64_t t_ns, double omega2_rad_s)
{
	ctl_window_push(&s->omega2, t_ns, omega2_rad_s);
}

void ctl_sss_push_tob(struct ctl_sss *s, int64_t t_ns, double tob_nm)
{
	ctl_window_push(&s->tob, t_ns, tob_nm);
}

double ctl_sss_of(const struct ctl_window_stats *st, double min_mean, bool *valid)
{
	double m = fabs(st->mean);
	*valid = st->full && st->n >= 2 && m >= min_mean;
	return *valid ? (st->max - st->min) / (2 * m) : 0;
}

void ctl_sss_eval(struct ctl_sss *s, int64_t now_ns, struct ctl_sss_out *out)
{
	ctl_window_expire(&s->omega2, now_ns);
	ctl_window_expire(&s->tob, now_ns);
	ctl_window_stats(&s->omega2, now_ns, &out->omega2_stats);
	ctl_window_stats(&s->tob, now_ns, &out->tob_stats);
	out->sss = ctl_sss_of(&out->omega2_stats, CTL_SSS_MIN_OMEGA_RAD_S, &out->valid);
	out->sss_tob = ctl_sss_of(&out->tob_stats, CTL_SSS_MIN_TOB_NM, &out->valid_tob);
}
