/*
 * rtctl_phases.c - a live run's phase summary from the ctl records (see
 * rtctl_phases.h).
 */
#include <stdlib.h>
#include <string.h>

#include "tools/rigsim/offline_report.h"
#include "tools/rtctl/rtctl_phases.h"

int rtctl_phases_open(struct rtctl_phases *p, const struct rtctl *x, int64_t t0_ns)
{
	memset(p, 0, sizeof *p);
	p->period_s = x->cfg.ctl.control.period_s;
	p->seed = x->cfg.plant.sim.seed;
	p->t0_ns = t0_ns;
	size_t cap = ctl_sss_capacity(x->cfg.ctl.safety.sss_window_s, p->period_s);
	p->mem = calloc(1, ctl_sss_bytes(cap));
	p->ctl = bus_reader_open(x->instance, CH_CTL, CH_TYPE_CTL, sizeof(struct ch_ctl_rec),
				 BUS_FROM_HEAD);
	if (!p->mem || !p->ctl) {
		fprintf(stderr, "rtctl run: the phase summary needs the ctl channel: %s\n",
			p->mem ? bus_errmsg() : "out of memory");
		free(p->mem);
		bus_reader_close(p->ctl);
		p->ctl = NULL;
		return -1;
	}
	ctl_sss_init(&p->w, cap, p->mem, x->cfg.ctl.safety.sss_window_s);
	rtctl_phases_begin(p, "start", 0);
	return 0;
}

void rtctl_phases_begin(struct rtctl_phases *p, const char *name, double at_s)
{
	double t_s = (double)(bus_now_ns() - p->t0_ns) * 1e-9;
	struct offline_result *r = &p->res;
	rtctl_phases_poll(p); /* the records so far belong to the phase before */
	if (r->nphases && (r->phases[r->nphases - 1].omega2.n == 0 || p->at_s == at_s))
		r->nphases--; /* empty, or of no scenario time: "start" before a phase at 0 */
	p->at_s = at_s;
	if (r->nphases > 0)
		r->phases[r->nphases - 1].t_end_s = t_s;
	if (r->nphases == OFFLINE_MAX_PHASES)
		return; /* the last phase goes on */
	offline_phase_begin(&r->phases[r->nphases++], name, t_s);
}

void rtctl_phases_poll(struct rtctl_phases *p)
{
	if (!p->ctl || p->res.nphases == 0)
		return; /* before the first phase began: nothing to add to */
	struct ch_ctl_rec c;
	uint64_t lost;
	struct offline_phase *ph = &p->res.phases[p->res.nphases - 1];
	while (bus_reader_next(p->ctl, &c, &lost) == 1) {
		p->lost += lost;
		struct offline_sample s = { .t_ns = c.h.t_ns, .omega2_rad_s = c.omega2_rad_s,
					    .wob_n = c.wob_n, .tob_nm = c.tob_nm,
					    .windup_rad = c.windup_rad };
		offline_phase_add(ph, &p->w, &s, p->period_s);
		if (p->have_trips && c.trips > p->last_trips) {
			ph->trips += c.trips - p->last_trips;
			p->res.trips += c.trips - p->last_trips;
		}
		p->last_trips = c.trips;
		p->have_trips = true;
		p->res.periods++;
	}
}

void rtctl_phases_close(struct rtctl_phases *p, FILE *out, const char *scenario,
			const char *config)
{
	if (!p->ctl)
		return;
	rtctl_phases_poll(p);
	double t_s = (double)(bus_now_ns() - p->t0_ns) * 1e-9;
	p->res.phases[p->res.nphases - 1].t_end_s = t_s;
	p->res.sim_s = t_s;
	if (p->lost)
		fprintf(out, "rtctl run: %llu ctl records were lost to the ring (rtctl was not "
			     "scheduled for too long): the summary lacks them\n",
			(unsigned long long)p->lost);
	fprintf(out, "rtctl run: the live run by phase, from rtloop's ctl records (compare with "
		     "rigsim --offline):\n");
	struct offline_report_info info = { scenario, config, p->seed, t_s };
	offline_report_text(out, &p->res, &info);
	free(p->mem);
	bus_reader_close(p->ctl);
	p->ctl = NULL;
}
