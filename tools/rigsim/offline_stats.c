/*
 * offline_stats.c - phase summaries (see offline_stats.h).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tools/rigsim/offline_stats.h"

void offline_welford_add(struct offline_welford *w, double x)
{
	if (w->n == 0) {
		w->min = w->max = x;
	} else {
		if (x < w->min)
			w->min = x;
		if (x > w->max)
			w->max = x;
	}
	w->n++;
	double d = x - w->mean;
	w->mean += d / (double)w->n;
	w->m2 += d * (x - w->mean);
}

double offline_welford_std(const struct offline_welford *w)
{
	return w->n > 1 ? sqrt(w->m2 / (double)(w->n - 1)) : 0.0;
}

void offline_phase_begin(struct offline_phase *p, const char *name, double t_s)
{
	memset(p, 0, sizeof *p);
	snprintf(p->name, sizeof p->name, "%s", name);
	p->t_begin_s = p->t_end_s = t_s;
}

void offline_phase_add(struct offline_phase *p, struct ctl_sss *w, const struct offline_sample *s,
		       double dt_s)
{
	offline_welford_add(&p->omega2, s->omega2_rad_s);
	offline_welford_add(&p->wob, s->wob_n);
	offline_welford_add(&p->tob, s->tob_nm);
	if (fabs(s->windup_rad) > p->windup_max_rad)
		p->windup_max_rad = fabs(s->windup_rad);
	if (fabs(s->omega2_rad_s) < OFFLINE_STUCK_RAD_S)
		p->stuck_s += dt_s;
	if (s->omega2_rad_s < 0)
		p->reversed_s += dt_s;
	ctl_sss_push_omega2(w, s->t_ns, s->omega2_rad_s);
	struct ctl_sss_out o;
	ctl_sss_eval(w, s->t_ns, &o);
	/* Only windows that lie wholly inside the phase count for it. */
	double window_s = w->omega2.window_ns * 1e-9;
	if (o.valid && s->t_ns * 1e-9 - p->t_begin_s >= window_s - 1e-9) {
		offline_welford_add(&p->sss, o.sss);
		p->sss_end = o.sss;
		p->sss_valid = true;
		if (o.sss > p->sss_max)
			p->sss_max = o.sss;
	}
	p->t_end_s = s->t_ns * 1e-9 + dt_s;
}
