/*
 * test_ctl_params.c - the [control], [telemetry] and [safety] schema: well
 * formed rows covering every field of struct ctl_params exactly once,
 * defaults that pass the cross checks (and the PHYSICS.md values), loading
 * and refusing INI text, a write/load round trip, and each cross-field rule.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/testutil.h"
#include "tests/rtloop/ctl_testlib.h"
#include "rtloop/cfg.h"
#include "rtloop/ctl_params.h"

static size_t field_size(enum cfg_type t)
{
	switch (t) {
	case CFG_DOUBLE:
		return sizeof(double);
	case CFG_INT:
	case CFG_ENUM:
		return sizeof(int);
	case CFG_BOOL:
		return sizeof(bool);
	case CFG_STRING:
		break;
	}
	return 0;
}

static void test_rows_well_formed(void **state)
{
	(void)state;
	size_t n;
	const struct cfg_key *k = ctl_params_keys(&n);
	assert_true(n > 50);
	static unsigned char owner[sizeof(struct ctl_params)];
	memset(owner, 0, sizeof owner);
	for (size_t i = 0; i < n; i++) {
		assert_true(!strcmp(k[i].section, "control") || !strcmp(k[i].section, "telemetry") ||
			    !strcmp(k[i].section, "safety") || !strcmp(k[i].section, "rig"));
		assert_non_null(k[i].def);
		assert_non_null(k[i].unit);
		assert_true(k[i].doc && strlen(k[i].doc) > 5);
		size_t sz = field_size(k[i].type);
		assert_true(sz > 0);
		assert_true(k[i].offset + sz <= sizeof(struct ctl_params));
		for (size_t b = 0; b < sz; b++) {
			assert_int_equal(owner[k[i].offset + b], 0); /* no two rows share a field */
			owner[k[i].offset + b] = 1;
		}
		if (k[i].type == CFG_DOUBLE || k[i].type == CFG_INT)
			assert_true(k[i].min <= k[i].max);
		for (size_t j = 0; j < i; j++)
			assert_false(!strcmp(k[i].section, k[j].section) && !strcmp(k[i].key, k[j].key));
	}
	/* every field covered: sorted by offset, each row sits exactly where
	 * the compiler puts the field after the previous one (its alignment, or
	 * 8 at the start of a section's struct), so no field can lack a row */
	const size_t starts[] = { offsetof(struct ctl_params, control),
				  offsetof(struct ctl_params, telemetry),
				  offsetof(struct ctl_params, safety) };
	size_t end = 0, rows = 0;
	for (size_t off = 0; off < sizeof(struct ctl_params); off++) {
		const struct cfg_key *row = NULL;
		for (size_t i = 0; i < n; i++)
			if (k[i].offset == off)
				row = &k[i];
		if (!row)
			continue;
		size_t sz = field_size(row->type);
		size_t align = sz;
		for (size_t j = 0; j < 3; j++)
			if (off == starts[j])
				align = 8;
		size_t want = (end + align - 1) / align * align;
		if (off != want)
			print_error("%s.%s at %zu, expected at %zu: a field has no row\n", row->section,
				    row->key, off, want);
		assert_int_equal(off, want);
		end = off + sz;
		rows++;
	}
	assert_int_equal(rows, n);
	assert_true(sizeof(struct ctl_params) - end < 8);
}

static void test_defaults(void **state)
{
	(void)state;
	struct ctl_params p;
	ct_params_default(&p); /* also asserts ctl_params_check() passes */
	assert_double_equal(p.control.period_s, 0.001, 0);
	assert_double_equal(p.control.wob_kp_m_s_per_n, 2e-5, 0);
	assert_double_equal(p.control.wob_ki_m_s2_per_n, 1e-4, 0);
	assert_double_equal(p.control.feed_max_m_s, 0.002, 0);
	assert_double_equal(p.safety.end_stop_rad, 120 * M_PI / 180, 1e-4);
	assert_double_equal(p.safety.windup_k_t_nm_per_rad, 0.1772, 0);
	assert_double_equal(p.safety.windup_j2_kg_m2, 0.011, 0);
	assert_double_equal(p.safety.sss_window_s, 5, 0);
	assert_double_equal(p.telemetry.depth_m / p.telemetry.sound_speed_m_s, 0.5172, 1e-4);
	assert_double_equal(p.telemetry.hold_period_s, 0.25, 0);
	assert_int_equal(p.telemetry.omega2_bits, 8);
	assert_int_equal(p.telemetry.delay, CTL_DELAY_OFF);
	assert_false(p.telemetry.hold);
	assert_false(p.safety.windup_trip);
	assert_int_equal(ctl_params_sweep_plateaus(&p.control), 60);
	assert_double_equal(ctl_params_delay_s(&p.telemetry), 0, 0);
}

static char *write_tmp(const char *text)
{
	static char path[64];
	snprintf(path, sizeof path, "/tmp/test_ctl_params.%d.XXXXXX", (int)getpid());
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	FILE *f = fdopen(fd, "w");
	assert_non_null(f);
	fputs(text, f);
	fclose(f);
	return path;
}

static int load(const char *text, struct ctl_params *p, char err[CFG_ERR_MAX])
{
	char *path = write_tmp(text);
	struct cfg_schema s = ctl_params_schema(p);
	int rc = cfg_load(path, &s, 1, NULL, 0, err);
	unlink(path);
	return rc;
}

static void test_load_ini(void **state)
{
	(void)state;
	struct ctl_params p;
	char err[CFG_ERR_MAX];
	assert_int_equal(load("[telemetry]\n"
			      "hold = true\n"
			      "delay = depth\n"
			      "depth_m = 2900\n"
			      "axial_delay = direct\n"
			      "axial_delay_s = 0.25\n"
			      "[control]\n"
			      "sweep_axial = feed\n"
			      "feedback_k_n_s2_per_rad = -1.5\n"
			      "[safety]\n"
			      "xbee_loss = alarm\n",
			      &p, err),
			 0);
	assert_true(p.telemetry.hold);
	assert_double_equal(ctl_params_delay_s(&p.telemetry), 0.5, 1e-12);
	assert_double_equal(ctl_params_axial_delay_s(&p.telemetry), 0.25, 0);
	assert_int_equal(p.control.sweep_axial, CTL_SWEEP_AXIAL_FEED);
	assert_int_equal(p.safety.xbee_loss, CTL_XBEE_LOSS_ALARM);
	assert_double_equal(p.control.feedback_k_n_s2_per_rad, -1.5, 0);
	assert_null(ctl_params_check(&p));

	assert_int_equal(load("[control]\nperiod_s = 1\n", &p, err), -1);
	assert_non_null(strstr(err, "control.period_s"));
	assert_int_equal(load("[telemetry]\ndelay = sometimes\n", &p, err), -1);
	assert_non_null(strstr(err, "off, direct, depth"));
}

/* cfg_write of the defaults loads back to the same text. */
static void test_write_round_trip(void **state)
{
	(void)state;
	struct ctl_params p, q;
	ct_params_default(&p);
	p.control.sweep_omega_steps = 7;
	p.telemetry.delay = CTL_DELAY_DIRECT;
	struct cfg_schema s = ctl_params_schema(&p);
	char *a = NULL, *b = NULL;
	size_t na = 0, nb = 0;
	FILE *f = open_memstream(&a, &na);
	cfg_write(f, &s, 1);
	fclose(f);
	char err[CFG_ERR_MAX];
	assert_int_equal(load(a, &q, err), 0);
	struct cfg_schema sq = ctl_params_schema(&q);
	f = open_memstream(&b, &nb);
	cfg_write(f, &sq, 1);
	fclose(f);
	assert_string_equal(a, b);
	assert_non_null(strstr(a, "[control]"));
	assert_non_null(strstr(a, "[telemetry]"));
	assert_non_null(strstr(a, "[safety]"));
	free(a);
	free(b);
}

struct rule {
	void (*mutate)(struct ctl_params *p);
	const char *key;
};

static void m_wob_range(struct ctl_params *p) { p->control.wob_min_n = 200; }
static void m_wob_sp(struct ctl_params *p) { p->control.wob_setpoint_n = 1; }
static void m_omega_sp(struct ctl_params *p) { p->control.omega_setpoint_rad_s = 100; }
static void m_omega_trip(struct ctl_params *p) { p->safety.omega1_trip_max_rad_s = 50; }
static void m_wob_trip(struct ctl_params *p) { p->safety.wob_trip_max_n = 80; }
static void m_pos(struct ctl_params *p) { p->safety.pos_min_m = 0.2; }
static void m_backoff(struct ctl_params *p) { p->safety.backoff_speed_m_s = 0.01; }
static void m_sweep_omega(struct ctl_params *p) { p->control.sweep_omega_last_rad_s = 70; }
static void m_sweep_wob(struct ctl_params *p) { p->control.sweep_wob_first_n = 2; }
static void m_sweep_n(struct ctl_params *p) { p->control.sweep_omega_steps = 1000; }
static void m_sweep_feed(struct ctl_params *p)
{
	p->control.sweep_axial = CTL_SWEEP_AXIAL_FEED;
	p->control.sweep_feed_last_m_s = 0.01;
}
static void m_hold(struct ctl_params *p)
{
	p->telemetry.hold = true;
	p->telemetry.hold_period_s = 1e-4;
}
static void m_quant(struct ctl_params *p)
{
	p->telemetry.omega2_quant = true;
	p->telemetry.omega2_min_rad_s = 5;
	p->telemetry.omega2_max_rad_s = 5;
}
static void m_delay_mem(struct ctl_params *p)
{
	p->control.period_s = 1e-5;
	p->telemetry.max_delay_s = 20;
}
static void m_windup(struct ctl_params *p) { p->safety.windup_margin_rad = 2.1; }
static void m_sss(struct ctl_params *p) { p->safety.sss_window_s = 0.0015; }

static void test_cross_rules(void **state)
{
	(void)state;
	static const struct rule rules[] = {
		{ m_wob_range, "wob_min_n" },	     { m_wob_sp, "wob_setpoint_n" },
		{ m_omega_sp, "omega_setpoint" },    { m_omega_trip, "omega1_trip_max" },
		{ m_wob_trip, "wob_trip" },	     { m_pos, "pos_min_m" },
		{ m_backoff, "backoff_speed" },	     { m_sweep_omega, "sweep_omega" },
		{ m_sweep_wob, "sweep_wob" },	     { m_sweep_n, "4096" },
		{ m_sweep_feed, "sweep_feed" },	     { m_hold, "hold_period_s" },
		{ m_quant, "omega2_min" },	     { m_delay_mem, "delay" },
		{ m_windup, "windup_margin" },	     { m_sss, "sss_window_s" },
	};
	for (size_t i = 0; i < sizeof rules / sizeof rules[0]; i++) {
		struct ctl_params p;
		ct_params_default(&p);
		rules[i].mutate(&p);
		const char *why = ctl_params_check(&p);
		if (!why || !strstr(why, rules[i].key))
			print_error("rule %zu: got \"%s\", wanted a reason naming %s\n", i,
				    why ? why : "(none)", rules[i].key);
		assert_non_null(why);
		assert_non_null(strstr(why, rules[i].key));
		const char *err = NULL;
		assert_null(ctl_controller_new(&p, &err));
		assert_string_equal(err, why);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rows_well_formed),
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_load_ini),
		cmocka_unit_test(test_write_round_trip),
		cmocka_unit_test(test_cross_rules),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
