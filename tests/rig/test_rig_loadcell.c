/*
 * test_rig_loadcell.c - loadcelld against rigsim's load cell on the CAN
 * hub rigsim hosts, with servod and stepperd, all as processes on a private
 * bus instance, the test playing rtloop (cmd; fixture: rig_can_fx.h):
 *   - loadcelld's WOB follows rigsim's truth within the sensor's noise with
 *     the carriage pressing the bit on the rock (stepperd);
 *   - with the bit turning on the rock (the top drive at 100 RPM, the test
 *     feeding to hold about 20 N), loadcelld's WOB and TOB follow the truth
 *     sample by sample within the bounds the configured noise and
 *     quantisation give ([sensors] *_sigma_*, *_lsb_*, loadcelld's
 *     *_lsb_*, loadcelld.tare_samples); then a tare requested through
 *     cmd.tare_seq (as rtloop's `tare` does) with the bit resting at rest
 *     on the rock under a light load (at most safety.tare_max_n, which
 *     rtloop accepts as off the rock) makes the new zero that load: WOB and
 *     TOB read truth minus their truth over the tare's own samples; and a
 *     second tare with the bit retracted off the rock at rest brings the
 *     zero back to the truth's (the load cell reads truth again);
 *   - a frozen load cell is flagged stale;
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "drivers/servo/cia402.h"
#include "shm/channels.h"
#include "tests/rig/rig_can_fx.h"
#include "tests/rig/rig_harness.h"
#include "tests/testutil.h"
#include "tools/rigsim/offline.h"

static void test_loadcell_follows_truth_and_freeze(void **state)
{
	(void)state;
	const char *sim[] = { "emulator.fault_loadcell_freeze_at_s=6", NULL };
	rc_rig_up(sim, true);
	struct ch_servo_rec s = { 0 };
	struct ch_truth_rec t;
	rc_hold(0, 0, 1500, false, &s, &t, NULL); /* the tare at start, at rest */
	/* feed until the bit presses rc_on the rock with 20 N or more (the test
	 * closing the loop rtloop would), then hold */
	rc_hold(0.001, 0, 900, false, &s, &t, NULL);
	for (int ms = 0; ms < 3000 && t.wob_n < 20; ms += 10)
		rc_hold(0.0003, 0, 10, false, &s, &t, NULL);
	rc_hold(0, 0, 500, false, &s, &t, NULL);
	/* compare record by record rc_on the time base */
	static struct ch_truth_rec tt[4096];
	size_t nt = 0;
	while (bus_reader_next(rc_tr, &tt[0], NULL) == 1)
		;
	struct ch_loadcell_rec l;
	while (bus_reader_next(rc_lr, &l, NULL) == 1)
		;
	int64_t t0 = bus_now_ns();
	double worst = 0, sum = 0;
	size_t n = 0;
	while (bus_now_ns() - t0 < 1000000000) {
		rc_cmd(0, 0);
		while (nt < 4096 && bus_reader_next(rc_tr, &tt[nt], NULL) == 1)
			nt++;
		while (bus_reader_next(rc_lr, &l, NULL) == 1) {
			for (size_t k = 0; k < nt; k++)
				if (llabs(tt[k].h.t_ns - l.h.t_ns) < 500000) {
					double e = l.wob_n - tt[k].wob_n;
					worst = fmax(worst, fabs(e));
					sum += e;
					n++;
					break;
				}
		}
		tu_sleep_ms(1);
	}
	print_message("WOB rc_on the rock: truth %.2f N, loadcelld %.2f N; %zu matched, error mean "
		      "%+.3f N, worst %.3f N (noise 0.05 N)\n",
		      tt[nt - 1].wob_n, l.wob_n, n, n ? sum / (double)n : 0, worst);
	print_message("carriage %.4f mm (%lld steps, %llu edges), rock at depth %.4f mm\n",
		      tt[nt - 1].carriage_m * 1e3, (long long)tt[nt - 1].carriage_steps,
		      (unsigned long long)tt[nt - 1].step_edges, tt[nt - 1].depth_m * 1e3);
	if (!(tt[nt - 1].wob_n > 5))
		rc_fail_with_logs("the bit is not rc_on the rock");
	assert_true(n > 500);
	assert_true(fabs(sum / (double)n) < 0.05);
	assert_true(worst < 0.4);
	assert_true(l.flags & CH_LOADCELL_TARED);
	/* frozen from 6 s: flagged stale */
	rc_hold(0, 0, 2500, false, &s, &t, NULL);
	assert_int_equal(bus_reader_latest(rc_lr, &l), 1);
	if (!(l.flags & CH_LOADCELL_STALE))
		rc_fail_with_logs("the frozen load cell was not flagged stale");
	rc_rig_down();
}

/* --- the bit turning rc_on the rock, and tares rc_on request --------------------- */

#define NREC 8192
static struct ch_truth_rec T[NREC];
static struct ch_loadcell_rec L[NREC];
static size_t nT, nL;
static struct ch_truth_rec t_last;
static struct ch_loadcell_rec l_last;

/* The top drive at omega; the feed holds truth WOB at wob_n (a P law rc_on
 * the truth, the test closing the loop rtloop would), or is feed_m_s when
 * wob_n is NAN. For ms, publishing cmd every millisecond; every truth and
 * loadcell record read goes to T and L (from their start when fresh). */
static void drive(double omega, double wob_n, double feed_m_s, int ms, bool fresh)
{
	if (fresh)
		nT = nL = 0;
	int64_t t0 = bus_now_ns();
	struct ch_servo_rec s;
	while (bus_now_ns() - t0 < (int64_t)ms * 1000000) {
		double feed = feed_m_s;
		if (!isnan(wob_n)) {
			feed = 2e-5 * (wob_n - t_last.wob_n); /* m/s per N: 50 ms time constant */
			feed = fmax(-1e-3, fmin(1e-3, feed));
		}
		rc_cmd(feed, omega);
		while (bus_reader_next(rc_tr, &t_last, NULL) == 1)
			if (nT < NREC)
				T[nT++] = t_last;
		while (bus_reader_next(rc_lr, &l_last, NULL) == 1)
			if (nL < NREC)
				L[nL++] = l_last;
		while (bus_reader_next(rc_sr, &s, NULL) == 1)
			;
		tu_sleep_ms(1);
	}
}

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
	return (x > y) - (x < y);
}

/*
 * The truth record of each loadcell record L[i] in *m (index into T, or -1).
 * A frame is sent in the cycle whose truth record counts it (lc_frames);
 * loadcelld counts the frames it decodes (sample_counter): the two differ by
 * the frames sent before loadcelld listened. That difference is taken as
 * the one most records give when matched by time (the latest truth record
 * at or before the hub's receive stamp; a late hub can make that the next
 * cycle's), and every record is then matched by count. Returns how many
 * records the time match put elsewhere.
 */
static size_t match(long *m)
{
	static int64_t d[NREC];
	size_t nd = 0;
	for (size_t i = 0, k = 0; i < nL; i++) {
		while (k + 1 < nT && T[k + 1].h.t_ns <= L[i].h.t_ns)
			k++;
		if (nT && T[k].h.t_ns <= L[i].h.t_ns)
			d[nd++] = (int64_t)T[k].lc_frames - (int64_t)L[i].sample_counter;
	}
	assert_true(nd > 0);
	static int64_t sorted[NREC];
	memcpy(sorted, d, nd * sizeof d[0]);
	qsort(sorted, nd, sizeof sorted[0], cmp_i64);
	int64_t c = sorted[0];
	for (size_t i = 0, best = 0; i < nd;) {
		size_t j = i;
		while (j < nd && sorted[j] == sorted[i])
			j++;
		if (j - i > best) {
			best = j - i;
			c = sorted[i];
		}
		i = j;
	}
	size_t off = 0;
	for (size_t i = 0; i < nd; i++)
		off += d[i] != c;
	for (size_t i = 0, k = 0; i < nL; i++) {
		uint64_t want = (uint64_t)((int64_t)L[i].sample_counter + c);
		while (k < nT && T[k].lc_frames < want)
			k++;
		m[i] = k < nT && T[k].lc_frames == want ? (long)k : -1;
	}
	return off;
}

/* What the configuration says the load cell's error may be. */
struct lc_noise {
	double sigma, lsb, enc; /* the sensor's noise and LSB, loadcelld's count */
	int tare_n;
};

/* The error of one channel over matched records: loadcelld minus (truth
 * minus zero). */
struct err_stats {
	size_t n;
	double mean, std, worst, truth_min, truth_max, truth_mean;
};

static struct err_stats errors(const long *m, bool tob, double zero)
{
	struct err_stats e = { .truth_min = INFINITY, .truth_max = -INFINITY };
	double s = 0, s2 = 0, st = 0;
	for (size_t i = 0; i < nL; i++) {
		if (m[i] < 0 || (L[i].flags & CH_LOADCELL_TARING))
			continue;
		double truth = tob ? T[m[i]].tob_nm : T[m[i]].wob_n;
		double x = (tob ? L[i].tob_nm : L[i].wob_n) - (truth - zero);
		e.n++;
		s += x;
		s2 += x * x;
		st += truth;
		e.worst = fmax(e.worst, fabs(x));
		e.truth_min = fmin(e.truth_min, truth);
		e.truth_max = fmax(e.truth_max, truth);
	}
	if (e.n) {
		e.mean = s / (double)e.n;
		e.std = sqrt(fmax(0, s2 / (double)e.n - e.mean * e.mean));
		e.truth_mean = st / (double)e.n;
	}
	return e;
}

/*
 * Asserts e within the noise's bounds: the error of one sample is the
 * sensor's Gaussian noise plus two roundings (the sensor's LSB, loadcelld's
 * count) minus the tare's error (its N samples' mean noise, and the
 * roundings' bias); so
 *   mean  <= 4 sigma sqrt(1/n + 1/N) + lsb + enc   (4 standard errors)
 *   std   <= 1.25 sqrt(sigma^2 + (lsb/2)^2 + (enc/2)^2)
 *   worst <= 6 sigma + 4 sigma / sqrt(N) + lsb + enc
 */
static void within_noise(const char *what, const struct err_stats *e, const struct lc_noise *z)
{
	double mean_b = 4 * z->sigma * sqrt(1.0 / (double)e->n + 1.0 / z->tare_n) + z->lsb + z->enc;
	double std_b = 1.25 * sqrt(z->sigma * z->sigma + 0.25 * (z->lsb * z->lsb + z->enc * z->enc));
	double worst_b = 6 * z->sigma + 4 * z->sigma / sqrt(z->tare_n) + z->lsb + z->enc;
	print_message("%s: %zu samples, truth %.4g..%.4g (mean %.4g); error mean %+.3g (bound %.3g), "
		      "std %.3g (bound %.3g, noise %.3g), worst %.3g (bound %.3g)\n",
		      what, e->n, e->truth_min, e->truth_max, e->truth_mean, e->mean, mean_b, e->std,
		      std_b, z->sigma, e->worst, worst_b);
	if (e->n < 300 || fabs(e->mean) > mean_b || e->std > std_b || e->worst > worst_b) {
		print_message("%s: not within the noise's bounds (or too few samples)\n", what);
		rc_fail_with_logs(what);
	}
}

/* Requests a tare (cmd.tare_seq + 1) and holds the rig (top drive 0, feed
 * 0) until loadcelld's records show it done (or rejected, or 5 s); T and L
 * from the request rc_on. The zero the tare should take, per channel: the
 * truth's mean over the samples the tare averaged (the records it flagged
 * taring, and the one that ended it). */
static void tare_now(int tare_n, double *zero_wob, double *zero_tob)
{
	rc_tare_seq++;
	nT = nL = 0;
	bool began = false, done = false;
	for (int ms = 0; ms < 5000 && !done; ms += 10) {
		size_t from = nL;
		drive(0, NAN, 0, 10, false);
		for (size_t i = from; i < nL; i++) {
			if (L[i].flags & CH_LOADCELL_TARING)
				began = true;
			else if (began)
				done = true;
		}
	}
	if (!began || !done)
		rc_fail_with_logs("the tare requested by cmd.tare_seq did not run to its end in 5 s");
	drive(0, NAN, 0, 20, false); /* the truth records of the last samples */
	static long m[NREC];
	size_t off = match(m);
	double sw = 0, st = 0;
	size_t n = 0, unmatched = 0;
	bool in = false;
	for (size_t i = 0; i < nL; i++) {
		bool taring = L[i].flags & CH_LOADCELL_TARING;
		if (!taring && !in)
			continue;
		if (m[i] < 0)
			unmatched++;
		else {
			sw += T[m[i]].wob_n;
			st += T[m[i]].tob_nm;
			n++;
		}
		if (!taring) { /* the sample that ended it */
			assert_false(L[i].flags & CH_LOADCELL_TARE_REJECTED);
			assert_true(L[i].flags & CH_LOADCELL_TARED);
			break;
		}
		in = true;
	}
	print_message("tare: %zu samples averaged (loadcelld.tare_samples %d), %zu without a truth "
		      "record, %zu matched by time elsewhere; truth over them %.4f N, %.6f N*m\n",
		      n + unmatched, tare_n, unmatched, off, sw / (double)n, st / (double)n);
	assert_int_equal(n + unmatched, (size_t)tare_n);
	assert_true(unmatched == 0);
	*zero_wob = sw / (double)n;
	*zero_tob = st / (double)n;
}

/* Over ms with the rig held (omega, wob_n as drive()), loadcelld's WOB and
 * TOB against truth minus the zeros. */
static void compare(const char *what, double omega, double wob_n, int ms, double zero_wob,
		    double zero_tob, const struct lc_noise *zw, const struct lc_noise *zt,
		    struct err_stats *ew, struct err_stats *et)
{
	drive(omega, wob_n, 0, ms, true);
	drive(omega, wob_n, 0, 20, false); /* the truth records of the last samples */
	static long m[NREC];
	size_t off = match(m), unmatched = 0;
	for (size_t i = 0; i < nL; i++)
		unmatched += m[i] < 0;
	print_message("%s: %zu loadcell records over %d ms, %zu without a truth record, %zu "
		      "matched by time elsewhere\n", what, nL, ms, unmatched, off);
	char w[160];
	*ew = errors(m, false, zero_wob);
	snprintf(w, sizeof w, "%s, WOB [N]", what);
	within_noise(w, ew, zw);
	*et = errors(m, true, zero_tob);
	snprintf(w, sizeof w, "%s, TOB [N*m]", what);
	within_noise(w, et, zt);
	assert_true(unmatched * 100 <= nL); /* (the last 20 ms' truth were read) */
}

static void test_loadcell_turning_on_rock_and_tare(void **state)
{
	(void)state;
	static struct offline_config cfg;
	char err[CFG_ERR_MAX];
	assert_int_equal(offline_config_load(&cfg, "config/sim.ini", NULL, 0, err), 0);
	const struct plant_sensors *ps = &cfg.plant.sensors;
	const struct lc_noise zw = { .sigma = ps->noise ? ps->wob_sigma_n : 0, .lsb = ps->wob_lsb_n,
				     .enc = cfg.loadcelld.force_lsb_n,
				     .tare_n = cfg.loadcelld.tare_samples };
	const struct lc_noise zt = { .sigma = ps->noise ? ps->tob_sigma_nm : 0, .lsb = ps->tob_lsb_nm,
				     .enc = cfg.loadcelld.torque_lsb_nm,
				     .tare_n = cfg.loadcelld.tare_samples };
	rc_rig_up(NULL, true);
	memset(&t_last, 0, sizeof t_last);
	struct ch_servo_rec s = { 0 };
	struct ch_truth_rec t;
	for (int ms = 0; ms < 10000 && s.cia402_state != CIA402_OPERATION_ENABLED; ms += 100)
		rc_hold(0, 0, 100, false, &s, &t, NULL);
	if (s.cia402_state != CIA402_OPERATION_ENABLED)
		rc_fail_with_logs("servod did not bring the drive to operation enabled in 10 s");
	drive(0, NAN, 0, 1000, true); /* the tare at start, at rest */
	if (!nL || !(l_last.flags & CH_LOADCELL_TARED) || (l_last.flags & CH_LOADCELL_TARING))
		rc_fail_with_logs("loadcelld has not tared at start");

	/* the bit turning rc_on the rock: 100 RPM, then the feed onto the rock
	 * and holding 20 N; 4 s to let the cycle develop, 3 s compared */
	const double omega = 100 * 2 * M_PI / 60;
	drive(omega, NAN, 0, 1000, true);
	drive(omega, 20, 0, 4000, true);
	if (!(t_last.wob_n > 10))
		rc_fail_with_logs("the feed did not bring the bit onto the rock");
	struct err_stats ew, et;
	compare("turning rc_on the rock", omega, 20, 3000, 0, 0, &zw, &zt, &ew, &et);
	double w2 = 0, dtheta = 0;
	for (size_t k = 0; k < nT; k++)
		w2 += T[k].omega2_rad_s;
	w2 /= (double)nT;
	dtheta = w2 * (double)(T[nT - 1].h.t_ns - T[0].h.t_ns) * 1e-9;
	print_message("the bit turned %.1f rev at %.1f RPM mean (top %.1f RPM), WOB %.1f N\n",
		      dtheta / (2 * M_PI), w2 * 60 / (2 * M_PI), T[nT - 1].omega1_rad_s * 60 / (2 * M_PI),
		      ew.truth_mean);
	assert_true(w2 > 0.5 * omega);
	/* TOB non-trivial: far above its noise */
	assert_true(et.truth_mean > 20 * zt.sigma + zt.lsb);

	/* the top drive stopped, the feed bringing the load down to 60% of
	 * safety.tare_max_n (what rtloop takes as off the rock), then still */
	double light = 0.6 * cfg.ctl.safety.tare_max_n;
	drive(0, light, 0, 3000, true);
	drive(0, NAN, 0, 1000, true);
	print_message("at rest rc_on the rock: WOB %.3f N, TOB %.5f N*m, bit %.4f rad/s\n",
		      t_last.wob_n, t_last.tob_nm, t_last.omega2_rad_s);
	if (!(t_last.wob_n > 0 && t_last.wob_n <= cfg.ctl.safety.tare_max_n))
		rc_fail_with_logs("the bit is not resting lightly rc_on the rock");
	double zw_a, zt_a;
	tare_now(zw.tare_n, &zw_a, &zt_a);
	/* a zero the comparisons can tell from the truth's */
	assert_true(zw_a > 20 * zw.sigma + zw.lsb);
	compare("after the tare rc_on the rock (zero: the load at tare)", 0, NAN, 1000, zw_a, zt_a, &zw,
		&zt, &ew, &et);
	double wob_a = ew.mean + ew.truth_mean - zw_a; /* what loadcelld read */

	/* retracted off the rock, at rest: the old zero shows as -load */
	drive(0, NAN, -0.5e-3, 1500, true);
	drive(0, NAN, 0, 1000, true);
	if (!(t_last.wob_n == 0 && t_last.carriage_m < cfg.plant.axial.rock_face_m + t_last.depth_m))
		rc_fail_with_logs("the bit did not come off the rock");
	compare("off the rock before the second tare (zero still the load's)", 0, NAN, 1000, zw_a,
		zt_a, &zw, &zt, &ew, &et);
	double wob_b = ew.mean + ew.truth_mean - zw_a;
	double zw_b, zt_b;
	tare_now(zw.tare_n, &zw_b, &zt_b);
	compare("after the tare off the rock (zero: the truth's)", 0, NAN, 1000, zw_b, zt_b, &zw, &zt,
		&ew, &et);
	double wob_c = ew.mean + ew.truth_mean - zw_b;
	print_message("loadcelld's WOB: %.3f N rc_on the rock after its tare, %.3f N off it, %.3f N "
		      "after the tare off the rock (the zero moved by %+.3f N)\n",
		      wob_a, wob_b, wob_c, zw_a - zw_b);
	rc_rig_down();
}

int main(void)
{
	tu_filter_from_env();
	rc_setup("rigload");
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_teardown(test_loadcell_follows_truth_and_freeze, rc_teardown),
		cmocka_unit_test_teardown(test_loadcell_turning_on_rock_and_tare, rc_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
