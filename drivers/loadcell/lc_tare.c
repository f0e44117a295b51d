/*
 * lc_tare.c - load-cell tare and over-range (see lc_tare.h).
 */
#include <math.h>

#include "drivers/loadcell/lc_tare.h"

void lc_tare_init(struct lc_tare *t, const struct lc_tare_params *p)
{
	*t = (struct lc_tare){ .p = *p, .state = LC_TARE_NONE };
}

void lc_tare_request(struct lc_tare *t)
{
	t->state = LC_TARE_RUNNING;
	t->n = 0;
	t->mf = t->m2f = t->mt = t->m2t = 0;
}

static void welford(double *m, double *m2, uint32_t n, double x)
{
	double d = x - *m;
	*m += d / n;
	*m2 += d * (x - *m);
}

void lc_tare_sample(struct lc_tare *t, double force_n, double torque_nm, struct lc_tared *out)
{
	if (t->state == LC_TARE_RUNNING) {
		t->n++;
		welford(&t->mf, &t->m2f, t->n, force_n);
		welford(&t->mt, &t->m2t, t->n, torque_nm);
		if (t->n >= t->p.samples) {
			double sf = t->n > 1 ? sqrt(t->m2f / (t->n - 1)) : 0;
			double st = t->n > 1 ? sqrt(t->m2t / (t->n - 1)) : 0;
			t->last_std_force_n = sf;
			t->last_std_torque_nm = st;
			if (sf <= t->p.max_std_force_n && st <= t->p.max_std_torque_nm) {
				t->off_force_n = t->mf;
				t->off_torque_nm = t->mt;
				t->state = LC_TARE_DONE;
			} else {
				t->state = LC_TARE_REJECTED;
			}
		}
	}
	out->force_n = force_n - t->off_force_n;
	out->torque_nm = torque_nm - t->off_torque_nm;
	out->over_range = fabs(out->force_n) > t->p.range_force_n ||
			  fabs(out->torque_nm) > t->p.range_torque_nm;
}
