/*
 * tune_paper.c - Table 1, derived quantities and findings (tune_paper.h).
 *
 * Invariants
 *  - The numbers in cols[] are the paper's, digit for digit (Table 1 and
 *    section 6.1); nothing else in this file is a constant of the paper.
 */
#include <math.h>
#include <stdio.h>

#include "tools/rigtune/tune_paper.h"

static const struct tune_paper_col cols[TUNE_PAPER_NCOLS] = {
	{ "simulated (field)", "Table 1, \"Simulated\"", 386.6, 617.6, 1.480, 0.5172, 0.25 },
	{ "bench (Table 1)", "Table 1, \"Experimental\"", 0.1772, 0.7083, 0.7074, 0.5172, 0.25 },
	{ "bench as built", "section 6.1: J2 = 0.011 kg m^2", 0.1772, 0.011, NAN, 0.5172, 0.25 },
};

const struct tune_paper_col *tune_paper_table(void)
{
	return cols;
}

void tune_paper_derive(const struct tune_paper_col *c, struct tune_paper_derived *d)
{
	d->wn_rad_s = sqrt(c->k_t_nm_per_rad / c->j2_kg_m2);
	d->wn_hz = d->wn_rad_s / (2.0 * M_PI);
	d->period_s = 2.0 * M_PI / d->wn_rad_s;
	d->wn_td_rad = d->wn_rad_s * c->t_delay_s;
	d->listed_over_rad_s = c->wn_listed / d->wn_rad_s;
	d->listed_over_hz = c->wn_listed / d->wn_hz;
}

/* " (the square of the ratio is 2.000: ...)" when it is near an integer. */
static void square_note(double ratio, char *buf, size_t n)
{
	const double r2 = ratio * ratio;
	if (fabs(r2 - round(r2)) < 0.005 && round(r2) >= 2.0)
		snprintf(buf, n, " (ratio squared %.4f: as if k_t/J2 were multiplied by %.0f)", r2,
			 round(r2));
	else
		buf[0] = '\0';
}

size_t tune_paper_findings(char out[][TUNE_PAPER_LINE], size_t max)
{
	size_t n = 0;
	struct tune_paper_derived d[TUNE_PAPER_NCOLS];
	for (int i = 0; i < TUNE_PAPER_NCOLS; i++)
		tune_paper_derive(&cols[i], &d[i]);
	const struct tune_paper_derived *fd = &d[0], *bd = &d[1], *ad = &d[2];
	for (int i = 0; i < 2 && n < max; i++) {
		char note[96];
		square_note(d[i].listed_over_rad_s, note, sizeof note);
		snprintf(out[n++], TUNE_PAPER_LINE,
			 "%s: omega_n is listed as %.4g \"Hz\", but sqrt(k_t/J2) = %.4f rad/s "
			 "= %.4f Hz; the listed value is %.3f times the frequency in Hz and "
			 "%.4f times it in rad/s%s, so it matches neither. rtrig derives "
			 "omega_n from k_t and J2.",
			 cols[i].name, cols[i].wn_listed, d[i].wn_rad_s, d[i].wn_hz,
			 d[i].listed_over_hz, d[i].listed_over_rad_s, note);
	}
	if (n < max)
		snprintf(out[n++], TUNE_PAPER_LINE,
			 "bench: Table 1 lists J2 = %.4g kg m^2, but the rig as built has %.3g "
			 "kg m^2 [6.1], %.1f times less: omega_n is %.2f rad/s (period %.2f s), "
			 "not %.3f rad/s, and omega_n t_d = %.2f rad instead of %.2f rad. With "
			 "the field delay the bench as built is much harder to control than the "
			 "field case it emulates (%.2f rad).",
			 cols[1].j2_kg_m2, cols[2].j2_kg_m2, cols[1].j2_kg_m2 / cols[2].j2_kg_m2,
			 ad->wn_rad_s, ad->period_s, bd->wn_rad_s, ad->wn_td_rad, bd->wn_td_rad,
			 fd->wn_td_rad);
	if (n < max)
		snprintf(out[n++], TUNE_PAPER_LINE,
			 "field vs bench: k_t differs by %.0f times and J2 by %.0f times, so the "
			 "two columns are not dynamically similar (omega_n ratio %.3f; with J2 "
			 "as built %.2f).",
			 cols[0].k_t_nm_per_rad / cols[1].k_t_nm_per_rad,
			 cols[0].j2_kg_m2 / cols[1].j2_kg_m2, fd->wn_rad_s / bd->wn_rad_s,
			 ad->wn_rad_s / fd->wn_rad_s);
	if (n < max)
		snprintf(out[n++], TUNE_PAPER_LINE,
			 "units: Table 1 gives t_delay = %.4g and T = %.4g without units "
			 "(seconds, from the text) and calls the stiffness k_th, which eq. 9 "
			 "writes K_c, the name eq. 19 gives the controller.",
			 cols[0].t_delay_s, cols[0].hold_s);
	return n;
}
