/*
 * ctl_zoh.c - zero-order hold on a fixed sampling grid (see ctl_zoh.h).
 */
#include <math.h>

#include "rtloop/ctl_zoh.h"

void ctl_zoh_init(struct ctl_zoh *z, double period_s)
{
	z->period_ns = period_s > 0 ? (int64_t)llround(period_s * 1e9) : 0;
	z->next_ns = 0;
	z->primed = false;
	z->held = (struct ctl_dh_sample){ 0 };
}

bool ctl_zoh_step(struct ctl_zoh *z, int64_t t_ns, const struct ctl_dh_sample *in,
		  struct ctl_dh_sample *out)
{
	bool latch;
	if (z->period_ns <= 0) {
		latch = true;
	} else if (!z->primed) {
		z->primed = true;
		z->next_ns = t_ns + z->period_ns;
		latch = true;
	} else if (t_ns >= z->next_ns) {
		/* next instant strictly after t_ns, on the grid */
		int64_t missed = (t_ns - z->next_ns) / z->period_ns;
		z->next_ns += (missed + 1) * z->period_ns;
		latch = true;
	} else {
		latch = false;
	}
	if (latch)
		z->held = *in;
	*out = z->held;
	return latch;
}
