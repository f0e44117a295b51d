/*
 * ctl_telemetry.c - hold, quantisers and delay lines composed into the
 * down-hole and axial paths (see ctl_telemetry.h).
 */
#include <math.h>

#include "rtloop/ctl_telemetry.h"

static double cap_delay(const struct ctl_params *p)
{
	const struct ctl_telemetry_params *t = &p->telemetry;
	return fmax(t->max_delay_s, fmax(ctl_params_delay_s(t), ctl_params_axial_delay_s(t)));
}

size_t ctl_telemetry_bytes(const struct ctl_params *p)
{
	return 4 * ctl_delay_bytes(ctl_delay_capacity(cap_delay(p), p->control.period_s));
}

void ctl_telemetry_init(struct ctl_telemetry *tm, const struct ctl_params *p, void *mem)
{
	tm->cap_delay_s = cap_delay(p);
	tm->cap = ctl_delay_capacity(tm->cap_delay_s, p->control.period_s);
	size_t one = ctl_delay_bytes(tm->cap);
	unsigned char *m = mem;
	ctl_delay_init(&tm->d_omega2, tm->cap, m, 0);
	ctl_delay_init(&tm->d_domega2, tm->cap, m + one, 0);
	ctl_delay_init(&tm->d_axial, tm->cap, m + 2 * one, 0);
	ctl_delay_init(&tm->d_valid, tm->cap, m + 3 * one, 0);
	ctl_zoh_init(&tm->zoh, 0);
	(void)ctl_telemetry_configure(tm, p);
}

bool ctl_telemetry_configure(struct ctl_telemetry *tm, const struct ctl_params *p)
{
	const struct ctl_telemetry_params *t = &p->telemetry;
	double td = ctl_params_delay_s(t), ta = ctl_params_axial_delay_s(t);
	if (td > tm->cap_delay_s || ta > tm->cap_delay_s)
		return false;
	int64_t old_zoh = tm->zoh.period_ns;
	struct ctl_zoh z;
	ctl_zoh_init(&z, t->hold ? t->hold_period_s : 0);
	if (z.period_ns != old_zoh) {
		z.held = tm->zoh.held; /* keep showing the last sample until the next instant */
		tm->zoh = z;
	}
	ctl_quant_init(&tm->q_omega2, t->omega2_quant, t->omega2_bits, t->omega2_min_rad_s,
		       t->omega2_max_rad_s);
	ctl_quant_init(&tm->q_domega2, t->domega2_quant, t->domega2_bits, t->domega2_min_rad_s2,
		       t->domega2_max_rad_s2);
	ctl_delay_set(&tm->d_omega2, td);
	ctl_delay_set(&tm->d_domega2, td);
	ctl_delay_set(&tm->d_valid, td);
	ctl_delay_set(&tm->d_axial, ta);
	return true;
}

void ctl_telemetry_downhole(struct ctl_telemetry *tm, int64_t t_ns, const struct ctl_dh_sample *in,
			    struct ctl_dh_out *out)
{
	out->latched = ctl_zoh_step(&tm->zoh, t_ns, in, &out->held);
	bool clipped = false;
	double w = ctl_quant_apply(&tm->q_omega2, out->held.omega2_rad_s, &clipped);
	double dw = ctl_quant_apply(&tm->q_domega2, out->held.domega2_rad_s2, &clipped);
	out->clipped = clipped;
	out->omega2_rad_s = ctl_delay_step(&tm->d_omega2, t_ns, w);
	out->domega2_rad_s2 = ctl_delay_step(&tm->d_domega2, t_ns, dw);
	out->valid = ctl_delay_step(&tm->d_valid, t_ns, out->held.valid ? 1.0 : 0.0) > 0.5;
}

double ctl_telemetry_axial(struct ctl_telemetry *tm, int64_t t_ns, double ref_n)
{
	return ctl_delay_step(&tm->d_axial, t_ns, ref_n);
}

void ctl_telemetry_axial_fill(struct ctl_telemetry *tm, double ref_n)
{
	ctl_delay_fill(&tm->d_axial, ref_n);
}

uint64_t ctl_telemetry_overruns(const struct ctl_telemetry *tm)
{
	return tm->d_omega2.overruns + tm->d_domega2.overruns + tm->d_axial.overruns;
}
