/*
 * test_tune_pade.c - Padé approximants of a delay and of the hold: the
 * paper's order-2 forms (eqs. 12 and 14) exactly, the all-pass property,
 * the low-frequency phase error bound (n!)^2/((2n)!(2n+1)!) (w t)^(2n+1),
 * convergence with the order, and the order chosen for a frequency.
 */
#include <complex.h>
#include <math.h>

#include "tests/rigtune/tune_fixture.h"
#include "tests/testutil.h"
#include "tools/rigtune/tune_pade.h"

static double complex ratio(const struct tune_poly *n, const struct tune_poly *d, double w)
{
	return tune_poly_eval(n, CMPLX(0, w)) / tune_poly_eval(d, CMPLX(0, w));
}

static void test_paper_order2(void **state)
{
	(void)state;
	const double t = 0.5172;
	struct tune_poly n, d;
	assert_int_equal(tune_pade_delay(t, 2, &n, &d), 0);
	/* (t^2 s^2 - 6 t s + 12) / (t^2 s^2 + 6 t s + 12), scaled by 1/12 */
	assert_int_equal(n.deg, 2);
	assert_int_equal(d.deg, 2);
	tf_close(n.c[0] * 12, t * t, 1e-15, "num s^2");
	tf_close(n.c[1] * 12, -6 * t, 1e-15, "num s");
	tf_close(n.c[2] * 12, 12, 1e-15, "num 1");
	tf_close(d.c[0] * 12, t * t, 1e-15, "den s^2");
	tf_close(d.c[1] * 12, 6 * t, 1e-15, "den s");
	/* the hold: 12 / (T^2 s^2 + 6 T s + 12) */
	const double T = 0.25;
	assert_int_equal(tune_pade_zoh(T, 2, &n, &d), 0);
	assert_int_equal(n.deg, 0);
	tf_close(n.c[0] / d.c[2], 1.0, 1e-15, "ZOH dc gain");
	tf_close(d.c[0] / d.c[2] * 12, T * T, 1e-15, "ZOH s^2");
	tf_close(d.c[1] / d.c[2] * 12, 6 * T, 1e-15, "ZOH s");
}

static void test_all_pass(void **state)
{
	(void)state;
	struct tune_poly n, d;
	for (int k = 1; k <= TUNE_PADE_MAXN; k++) {
		assert_int_equal(tune_pade_delay(0.7, k, &n, &d), 0);
		for (double w = 0.01; w < 1000; w *= 3.7)
			tf_close(cabs(ratio(&n, &d, w)), 1.0, 1e-12, "|Pade(jw)|");
	}
}

static void test_low_frequency_bound(void **state)
{
	(void)state;
	/* phase error = C_n x^(2n+1) (1 + O(x^2)): within 10% for x <= 0.5 */
	const double xs[] = { 0.2, 0.35, 0.5 };
	for (int n = 1; n <= 4; n++)
		for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
			const double x = xs[i],
				     bound = tune_pade_error_coeff(n) * pow(x, 2 * n + 1);
			struct tune_poly p, q;
			assert_int_equal(tune_pade_delay(1.0, n, &p, &q), 0);
			/* the phase error itself, independently of tune_pade_error */
			const double err = fabs(carg(ratio(&p, &q, x) * cexp(CMPLX(0, x))));
			if (!(err <= 1.1 * bound && err >= 0.9 * bound)) {
				print_error("n %d x %g: phase error %.6g, bound %.6g\n", n, x, err,
					    bound);
				fail();
			}
			tf_close(tune_pade_error(n, x), 2 * sin(err / 2), 1e-14, "chord");
		}
	/* the coefficients: 1/12, 1/720, 1/100800 */
	tf_close(tune_pade_error_coeff(1), 1.0 / 12, 1e-17, "C1");
	tf_close(tune_pade_error_coeff(2), 1.0 / 720, 1e-18, "C2");
	tf_close(tune_pade_error_coeff(3), 1.0 / 100800, 1e-20, "C3");
}

static void test_convergence_and_order(void **state)
{
	(void)state;
	/* at w t = 3 the error falls with every order */
	double prev = INFINITY;
	for (int n = 1; n <= 8; n++) {
		const double e = tune_pade_error(n, 3.0);
		assert_true(e < prev);
		prev = e;
	}
	assert_true(prev < 1e-6);
	/* order 2 is poor well above 1/t: 0.5 rad of phasor error by w t = 3 */
	assert_true(tune_pade_error(2, 3.0) > 0.1);
	const int n = tune_pade_order(5.0, 1e-3, 2);
	assert_true(tune_pade_error(n, 5.0) <= 1e-3);
	assert_true(tune_pade_error(n - 1, 5.0) > 1e-3);
	assert_int_equal(tune_pade_order(0.0, 1e-3, 2), 2);
	/* zero delay and zero hold are exactly 1 */
	struct tune_poly p, q;
	assert_int_equal(tune_pade_delay(0.0, 3, &p, &q), 0);
	assert_int_equal(p.deg + q.deg, 0);
	assert_int_equal(tune_pade_delay(1.0, 0, &p, &q), -1);
	assert_int_equal(tune_pade_delay(1.0, TUNE_PADE_MAXN + 1, &p, &q), -1);
}

static void test_zoh_orders(void **state)
{
	(void)state;
	/* the hold's approximant tends to the exact hold at every order */
	const double T = 0.25;
	for (int n = 2; n <= 10; n += 2) {
		struct tune_poly p, q;
		assert_int_equal(tune_pade_zoh(T, n, &p, &q), 0);
		assert_int_equal(p.deg, n - 1 - (n - 1) % 2); /* odd powers only survive */
		const double w = 4.0;
		const double complex exact = tune_zoh_eval(T, CMPLX(0, w));
		const double e = cabs(ratio(&p, &q, w) - exact);
		assert_true(e < (n == 2 ? 3e-3 : 1e-6));
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_paper_order2),
		cmocka_unit_test(test_all_pass),
		cmocka_unit_test(test_low_frequency_bound),
		cmocka_unit_test(test_convergence_and_order),
		cmocka_unit_test(test_zoh_orders),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
