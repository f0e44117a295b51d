/*
 * test_loadcell_codec.c - the load cell's frame layouts (the default TPDO of
 * two int32, and narrower, big-endian and unsigned fields) on byte-exact
 * frames, refused layouts and frames, and the tare: accepted when quiet,
 * rejected when noisy (offsets kept), over-range on the tared values.
 */
#include <math.h>
#include <string.h>

#include "drivers/loadcell/lc_frame.h"
#include "drivers/loadcell/lc_tare.h"
#include "tests/testutil.h"

static void test_default_layout(void **state)
{
	(void)state;
	struct lc_layout l;
	lc_layout_default(&l, 0x10);
	assert_null(lc_layout_check(&l));
	/* 50 N = 50000 mN = 0x0000C350; -0.0765 N*m = -76500 uN*m */
	struct can_frame f = { .can_id = 0x190, .len = 8,
			       .data = { 0x50, 0xC3, 0x00, 0x00, 0x2C, 0xD5, 0xFE, 0xFF } };
	struct lc_reading r;
	assert_int_equal(lc_decode(&l, &f, &r), LC_OK);
	assert_int_equal(r.raw_force, 50000);
	assert_int_equal(r.raw_torque, -76500);
	assert_true(fabs(r.force_n - 50.0) < 1e-12);
	assert_true(fabs(r.torque_nm + 0.0765) < 1e-12);
	f.can_id = 0x191;
	assert_int_equal(lc_decode(&l, &f, &r), LC_OTHER_ID);
	f.can_id = 0x190 | CAN_RTR_FLAG;
	assert_int_equal(lc_decode(&l, &f, &r), LC_OTHER_ID);
	f.can_id = 0x190;
	f.len = 7;
	assert_int_equal(lc_decode(&l, &f, &r), LC_TOO_SHORT);
}

static void test_other_layouts(void **state)
{
	(void)state;
	struct lc_layout l = {
		.cob_id = 0x2A0,
		.force = { .offset = 1, .bytes = 2, .is_signed = true, .big_endian = true,
			   .si_per_count = 0.01 },
		.torque = { .offset = 4, .bytes = 3, .is_signed = false, .si_per_count = 1e-5 },
	};
	assert_null(lc_layout_check(&l));
	struct can_frame f = { .can_id = 0x2A0, .len = 7,
			       .data = { 0xEE, 0xFF, 0x38, 0xEE, 0x10, 0x27, 0x00 } };
	struct lc_reading r;
	assert_int_equal(lc_decode(&l, &f, &r), LC_OK);
	assert_int_equal(r.raw_force, -200); /* 0xFF38 big-endian, signed */
	assert_true(fabs(r.force_n + 2.0) < 1e-12);
	assert_int_equal(r.raw_torque, 10000); /* 0x002710 little-endian */
	assert_true(fabs(r.torque_nm - 0.1) < 1e-12);
	/* signed 3-byte field sign-extends */
	l.torque.is_signed = true;
	f.data[6] = 0x80;
	assert_int_equal(lc_decode(&l, &f, &r), LC_OK);
	assert_int_equal(r.raw_torque, (int32_t)0xFF802710);

	struct lc_layout bad = l;
	bad.torque.offset = 6;
	assert_non_null(lc_layout_check(&bad)); /* past 8 bytes */
	bad = l;
	bad.torque.offset = 2;
	assert_string_equal(lc_layout_check(&bad), "force and torque fields overlap");
	bad = l;
	bad.force.bytes = 5;
	assert_non_null(lc_layout_check(&bad));
	bad = l;
	bad.force.si_per_count = 0;
	assert_non_null(lc_layout_check(&bad));
	bad = l;
	bad.cob_id = 0x800;
	assert_non_null(lc_layout_check(&bad));
}

static void test_tare(void **state)
{
	(void)state;
	struct lc_tare_params p = { .samples = 100, .max_std_force_n = 0.2, .max_std_torque_nm = 0.002,
				    .range_force_n = 500, .range_torque_nm = 2 };
	struct lc_tare t;
	lc_tare_init(&t, &p);
	struct lc_tared o;
	lc_tare_sample(&t, 3.0, 0.01, &o);
	assert_true(o.force_n == 3.0); /* no tare yet */
	lc_tare_request(&t);
	for (int i = 0; i < 100; i++) {
		lc_tare_sample(&t, 3.0 + (i % 2 ? 0.1 : -0.1), 0.01, &o);
		if (i < 99)
			assert_true(o.force_n > 2.8); /* unchanged while taring */
	}
	assert_int_equal(t.state, LC_TARE_DONE);
	lc_tare_sample(&t, 3.0, 0.01, &o);
	assert_true(fabs(o.force_n) < 1e-12);
	assert_true(fabs(o.torque_nm) < 1e-12);
	/* a noisy tare is rejected and keeps the offsets */
	lc_tare_request(&t);
	for (int i = 0; i < 100; i++)
		lc_tare_sample(&t, 10.0 + (i % 2 ? 5 : -5), 0.01, &o);
	assert_int_equal(t.state, LC_TARE_REJECTED);
	assert_true(t.last_std_force_n > 0.2);
	lc_tare_sample(&t, 3.0, 0.01, &o);
	assert_true(fabs(o.force_n) < 1e-12);
	/* over range, both signs, on the tared value */
	lc_tare_sample(&t, 503.5, 0.01, &o);
	assert_true(o.over_range);
	lc_tare_sample(&t, 502.5, 0.01, &o);
	assert_false(o.over_range);
	lc_tare_sample(&t, 3.0, -2.5, &o);
	assert_true(o.over_range);
}

/* The emulated load cell's encoder is the decoder's inverse, to the count,
 * in every width, signedness and byte order; out-of-range values clamp. */
static void test_encode_round_trip(void **state)
{
	(void)state;
	struct lc_layout l;
	lc_layout_default(&l, 2);
	struct can_frame f;
	struct lc_reading r;
	bool clip;
	lc_encode(&l, 51.2346, -0.012345, &f, &clip);
	assert_false(clip);
	assert_int_equal(f.can_id, 0x182);
	assert_int_equal(f.len, 8);
	/* 51235 mN = 0x0000C823 little-endian, -12345 uN*m = 0xFFFFCFC7 */
	const uint8_t want[8] = { 0x23, 0xC8, 0x00, 0x00, 0xC7, 0xCF, 0xFF, 0xFF };
	assert_memory_equal(f.data, want, 8);
	assert_int_equal(lc_decode(&l, &f, &r), LC_OK);
	assert_int_equal(r.raw_force, 51235);
	assert_int_equal(r.raw_torque, -12345);
	for (int be = 0; be < 2; be++)
		for (int sg = 0; sg < 2; sg++)
			for (int bytes = 1; bytes <= 4; bytes++) {
				struct lc_layout m = { .cob_id = 0x321,
						       .force = { 0, (uint8_t)bytes, sg, be, 0.5 },
						       .torque = { 4, (uint8_t)bytes, sg, be, 0.25 } };
				double lim = ldexp(1.0, 8 * bytes - (sg ? 1 : 0)) - 1;
				double fv = 0.5 * (sg ? -lim / 3 : lim / 3), tv = 0.25 * (lim / 5);
				fv = 0.5 * round(fv / 0.5);
				tv = 0.25 * round(tv / 0.25);
				lc_encode(&m, fv, tv, &f, &clip);
				assert_false(clip);
				assert_int_equal(lc_decode(&m, &f, &r), LC_OK);
				assert_true(fabs(r.force_n - fv) < 1e-9 && fabs(r.torque_nm - tv) < 1e-9);
				lc_encode(&m, 1e12, -1e12, &f, &clip);
				assert_true(clip);
				assert_int_equal(lc_decode(&m, &f, &r), LC_OK);
				assert_true(fabs(r.force_n - 0.5 * lim) < 1e-9);
				assert_true(r.torque_nm <= 0.0);
			}
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_default_layout),
		cmocka_unit_test(test_other_layouts),
		cmocka_unit_test(test_tare),
		cmocka_unit_test(test_encode_round_trip),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
