/*
 * ctl_quant.c - mid-tread N-bit quantiser (see ctl_quant.h).
 */
#include <math.h>

#include "rtloop/ctl_quant.h"

void ctl_quant_init(struct ctl_quant *qz, bool on, int bits, double min, double max)
{
	qz->on = on;
	if (!on) {
		qz->q = 0;
		qz->code_min = qz->code_max = 0;
		return;
	}
	qz->q = (max - min) / (double)((1L << bits) - 1);
	/* levels inside [min, max]; the 1e-9 keeps an exact edge level in */
	qz->code_min = (long)ceil(min / qz->q - 1e-9);
	qz->code_max = (long)floor(max / qz->q + 1e-9);
}

double ctl_quant_apply(const struct ctl_quant *qz, double x, bool *clipped)
{
	if (!qz->on)
		return x;
	long zero = qz->code_min > 0 ? qz->code_min : qz->code_max < 0 ? qz->code_max : 0;
	if (!isfinite(x)) {
		*clipped = true;
		return (double)zero * qz->q;
	}
	double c = round(x / qz->q);
	if (c < (double)qz->code_min) {
		*clipped = true;
		c = (double)qz->code_min;
	} else if (c > (double)qz->code_max) {
		*clipped = true;
		c = (double)qz->code_max;
	}
	return c * qz->q;
}
