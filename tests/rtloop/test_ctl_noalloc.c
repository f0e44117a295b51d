/*
 * test_ctl_noalloc.c - proves ctl_controller_step() never touches the heap.
 * Linked with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free:
 * every heap call from our objects and libraries goes through the counters
 * below. The controller is created (one allocation expected), then driven
 * through every mode, the sweep, telemetry emulation with all stages on,
 * requests accepted and refused, live parameter changes, a trip, its
 * sequence, refused and accepted resets, stale and non-finite inputs:
 * zero heap calls. Then freed (one free).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tests/alloc_count.h"
#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"

/* The counters do see our allocations (so a zero below means something). */
static void test_wrap_counts(void **state)
{
	(void)state;
	static void *volatile sink; /* keeps the compiler from eliding the calls */
	alloc_count_zero();
	alloc_counting = 1;
	sink = malloc(32);
	sink = realloc(sink, 64);
	free(sink);
	sink = calloc(2, 8);
	free(sink);
	alloc_counting = 0;
	assert_int_equal(alloc_n_malloc, 1);
	assert_int_equal(alloc_n_realloc, 1);
	assert_int_equal(alloc_n_calloc, 1);
	assert_int_equal(alloc_n_free, 2);
}

static void osc(struct ct_rig *r, double t, double *w2, double *dw2)
{
	*w2 = r->omega1_rad_s * (1 + 0.6 * sin(2 * M_PI * 0.8 * t));
	*dw2 = r->omega1_rad_s * 0.6 * 2 * M_PI * 0.8 * cos(2 * M_PI * 0.8 * t);
}

static void req(struct ct_rig *r, struct ctl_request q)
{
	ct_rig_step_req(r, &q, 1);
}

static void test_step_never_allocates(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p);
	p.telemetry.hold = true;
	p.telemetry.delay = CTL_DELAY_DEPTH;
	p.telemetry.axial_delay = CTL_DELAY_DIRECT;
	p.telemetry.axial_delay_s = 0.1;
	p.telemetry.omega2_quant = true;
	p.telemetry.domega2_quant = true;
	p.control.feedback_k_n_s2_per_rad = -1;
	p.control.feedback_zc_per_s = 5;
	p.control.sweep_omega_steps = 2;
	p.control.sweep_wob_steps = 2;
	p.control.sweep_settle_s = 0.2;
	p.control.sweep_record_s = 0.3;
	p.safety.sss_window_s = 2;
	assert_null(ctl_params_check(&p));
	struct ctl_params live = p;
	live.control.wob_kp_m_s_per_n = 1.5e-5;
	live.telemetry.delay = CTL_DELAY_DIRECT;
	live.telemetry.delay_s = 1.0;
	struct ctl_params bad = p;
	bad.control.period_s = 0.002;

	struct ct_rig r;
	alloc_count_zero();
	alloc_counting = 1;
	ct_rig_init(&r, &p, 1e-4);
	alloc_counting = 0;
	assert_int_equal(alloc_n_malloc + alloc_n_calloc, 1); /* one block for everything */
	assert_int_equal(alloc_n_realloc + alloc_n_free, 0);
	r.downhole = osc;

	alloc_count_zero();
	alloc_counting = 1;
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_FEEDBACK }); /* refused */
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_OPEN_LOOP });
	req(&r, (struct ctl_request){ .kind = CTL_REQ_FEED, .value = 1e-4 });
	req(&r, (struct ctl_request){ .kind = CTL_REQ_FEED, .value = 1 }); /* refused */
	ct_rig_run(&r, 2);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_WOB });
	req(&r, (struct ctl_request){ .kind = CTL_REQ_WOB, .value = 40 });
	ct_rig_run(&r, 3);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_FEEDBACK });
	ct_rig_run(&r, 6); /* SSS window fills, windup, quantiser, delays, hold */
	req(&r, (struct ctl_request){ .kind = CTL_REQ_PARAMS, .params = &live });
	req(&r, (struct ctl_request){ .kind = CTL_REQ_PARAMS, .params = &bad }); /* refused */
	req(&r, (struct ctl_request){ .kind = CTL_REQ_TOP_SPEED, .value = 15 });
	ct_rig_run(&r, 2);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_WOB });
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_SWEEP });
	for (int i = 0; i < 20000 && r.out.mode == CTL_MODE_SWEEP; i++)
		ct_rig_step(&r);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_WOB });
	ct_rig_run(&r, 2);
	r.in.chan[CTL_CHAN_XBEE] = CTL_STALE; /* alarm in wob */
	r.in.omega2_rad_s = NAN;
	ct_rig_run(&r, 0.5);
	r.in.chan[CTL_CHAN_XBEE] = CTL_FRESH;
	r.in.chan[CTL_CHAN_SERVO] = CTL_DEAD; /* trip */
	ct_rig_run(&r, 0.5);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_RESET }); /* refused: sequence */
	ct_rig_run(&r, 4);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_RESET }); /* refused: persists */
	r.in.chan[CTL_CHAN_SERVO] = CTL_FRESH;
	ct_rig_run(&r, 0.1);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_RESET });
	req(&r, (struct ctl_request){ .kind = CTL_REQ_MODE, .mode = CTL_MODE_WOB });
	ct_rig_run(&r, 1);
	req(&r, (struct ctl_request){ .kind = CTL_REQ_ESTOP });
	ct_rig_run(&r, 3);
	alloc_counting = 0;

	assert_int_equal(r.out.safety, CTL_SAFETY_TRIPPED);
	assert_int_equal(r.out.trips, 2);
	size_t n;
	ctl_controller_sweep_table(r.c, &n);
	assert_int_equal(n, 4);
	if (alloc_count_total())
		print_error("heap calls in the cycle: malloc %ld calloc %ld realloc %ld free %ld\n",
			    alloc_n_malloc, alloc_n_calloc, alloc_n_realloc, alloc_n_free);
	assert_int_equal(alloc_count_total(), 0);

	alloc_count_zero();
	alloc_counting = 1;
	ct_rig_free(&r);
	alloc_counting = 0;
	assert_int_equal(alloc_n_free, 1);
	assert_int_equal(alloc_n_malloc + alloc_n_calloc + alloc_n_realloc, 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_wrap_counts),
		cmocka_unit_test(test_step_never_allocates),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
