/*
 * test_plant_params.c - the plant's configuration: the schema defaults are
 * PHYSICS.md's numbers; config/sim.ini names every key with its unit and
 * default and loads to exactly the defaults; overrides apply; bad values
 * and inconsistent combinations are refused with the key named.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigsim/plant_fixture.h"
#include "tools/rigsim/offline.h"
#include "tests/testutil.h"

static const char *sim_ini(void)
{
	const char *p = getenv("RTRIG_SIM_INI");
	return p ? p : "config/sim.ini";
}

/* The rig's file holds every program's sections: load it as a program does. */
static void load_ok(struct plant_params *p, const char *path, const char *const *ov, size_t nov)
{
	char err[CFG_ERR_MAX];
	static struct offline_config c;
	memset(&c, 0, sizeof c);
	int rc = offline_config_load(&c, path, ov, nov, err);
	if (rc)
		print_error("load: %s\n", err);
	assert_int_equal(rc, 0);
	*p = c.plant;
}

static void test_defaults_are_physics(void **state)
{
	(void)state;
	struct plant_params p;
	char err[CFG_ERR_MAX];
	assert_int_equal(plant_params_defaults(&p, err), 0);
	assert_true(p.rig.k_t_nm_rad == 0.1772);
	assert_true(p.rig.c2_nms_rad == 0.001);
	assert_true(p.rig.j2_kg_m2 == 0.011);
	assert_true(fabs(p.rig.stop_windup_rad - 2.0 * M_PI / 3.0) < 1e-15);
	assert_true(p.rock.mu == 0.07 && p.rock.a == 0.6 && p.rock.b == -0.49);
	assert_true(p.rock.rpm0_rpm == 5.0);
	assert_true(p.topdrive.lag_s == 0.020);
	assert_int_equal(p.axial.mode, PLANT_AXIAL_STEPS);
	assert_true(p.axial.pitch_m == 0.002);
	assert_int_equal(p.axial.steps_per_rev, 200);
	assert_int_equal(p.axial.microsteps, 16);
	assert_true(fabs(plant_params_step_m(&p.axial) - 0.625e-6) < 1e-18);
	assert_true(p.axial.k_ax_n_m == 1e6);
	/* 0.625 N per step on bottom */
	assert_true(fabs(p.axial.k_ax_n_m * plant_params_step_m(&p.axial) - 0.625) < 1e-12);
	/* 0.05 mm/rev at 50 N */
	assert_true(fabs(p.axial.penetration_m_rev_n * 50 - 0.05e-3) < 1e-15);
	assert_true(p.sensors.loadcell_rate_hz == 1000 && p.sensors.servo_rate_hz == 1000);
	assert_true(p.sensors.gyro_rate_hz == 100);
	assert_true(p.sensors.noise);
	assert_int_equal(p.sim.coupling, PLANT_COUPLING_SPRING);
	assert_true(p.sim.step_s == 0.001);
	assert_int_equal(plant_params_check(&p, err), 0);
}

/* For every key of every table: sim.ini sets it in its section, and the
 * comment block above it states the default and the unit. */
static void test_sim_ini_documents_every_key(void **state)
{
	(void)state;
	struct plant_params p;
	struct cfg_schema s[PLANT_NSCHEMAS];
	plant_params_schemas(&p, s);
	FILE *f = fopen(sim_ini(), "r");
	if (!f)
		print_error("cannot open %s (run from the repository root)\n", sim_ini());
	assert_non_null(f);
	char lines[400][256];
	int n = 0;
	while (n < 400 && fgets(lines[n], sizeof lines[n], f))
		n++;
	fclose(f);
	size_t nkeys = 0;
	for (size_t i = 0; i < PLANT_NSCHEMAS; i++) {
		for (size_t j = 0; j < s[i].nkeys; j++, nkeys++) {
			const struct cfg_key *k = &s[i].keys[j];
			char sect[64], assign[64];
			snprintf(sect, sizeof sect, "[%s]", k->section);
			snprintf(assign, sizeof assign, "%s = ", k->key);
			assert_non_null(k->unit);
			assert_non_null(k->doc);
			assert_non_null(k->def);
			int in_sect = 0, found = 0;
			for (int l = 0; l < n && !found; l++) {
				if (lines[l][0] == '[')
					in_sect = !strncmp(lines[l], sect, strlen(sect));
				if (!in_sect || strncmp(lines[l], assign, strlen(assign)))
					continue;
				found = 1;
				int has_def = 0, has_unit = !*k->unit;
				char want_def[96];
				snprintf(want_def, sizeof want_def, "default %s", k->def);
				for (int c = l - 1; c >= 0 && lines[c][0] == ';'; c--) {
					const char *d = strstr(lines[c], want_def);
					if (d && (d[strlen(want_def)] == ',' || d[strlen(want_def)] == '\n' ||
						  d[strlen(want_def)] == ' '))
						has_def = 1;
					if (*k->unit && strstr(lines[c], k->unit))
						has_unit = 1;
				}
				if (!has_def || !has_unit)
					print_error("%s.%s: comment lacks \"%s\" or unit \"%s\"\n", k->section,
						    k->key, want_def, k->unit);
				assert_true(has_def && has_unit);
			}
			if (!found)
				print_error("%s: %s.%s is not set in the file\n", sim_ini(), k->section,
					    k->key);
			assert_true(found);
		}
	}
	assert_true(nkeys >= 30);
}

static void test_sim_ini_is_defaults(void **state)
{
	(void)state;
	struct plant_params file, def;
	char err[CFG_ERR_MAX];
	load_ok(&file, sim_ini(), NULL, 0);
	memset(&def, 0, sizeof def);
	assert_int_equal(plant_params_defaults(&def, err), 0);
	assert_memory_equal(&file, &def, sizeof def);
}

static void test_overrides(void **state)
{
	(void)state;
	const char *ov[] = { "plant.step_s=0.0005", "plant.coupling=rigid", "rock.b=-0.3",
			     "sensors.noise=off", "axial.mode=force", "plant.seed=99" };
	struct plant_params p;
	load_ok(&p, sim_ini(), ov, sizeof ov / sizeof ov[0]);
	assert_true(p.sim.step_s == 0.0005);
	assert_int_equal(p.sim.coupling, PLANT_COUPLING_RIGID);
	assert_true(p.rock.b == -0.3);
	assert_false(p.sensors.noise);
	assert_int_equal(p.axial.mode, PLANT_AXIAL_FORCE);
	assert_int_equal(p.sim.seed, 99);
}

static void expect_refusal(const char *ov, const char *needle)
{
	struct plant_params p;
	char err[CFG_ERR_MAX];
	const char *const o[] = { ov };
	int rc = plant_params_load(&p, NULL, o, 1, err);
	if (rc == 0 || !strstr(err, needle))
		print_error("--set %s: rc %d, message \"%s\", expected it to name \"%s\"\n", ov, rc,
			    err, needle);
	assert_int_equal(rc, -1);
	assert_non_null(strstr(err, needle));
}

static void test_refusals(void **state)
{
	(void)state;
	expect_refusal("rig.j2_kg_m2=0", "rig.j2_kg_m2");
	expect_refusal("rig.k_t_nm_per_rad=-1", "rig.k_t_nm_per_rad");
	expect_refusal("rock.b=-1", "rock.b"); /* the law diverges at zero speed */
	expect_refusal("plant.step_s=0", "plant.step_s");
	expect_refusal("plant.coupling=glued", "plant.coupling");
	expect_refusal("axial.mode=push", "axial.mode");
	expect_refusal("rig.nonsense=1", "rig.nonsense");
	/* cross-key checks */
	expect_refusal("plant.step_s=0.0003", "sensors.loadcell_rate_hz");
	expect_refusal("sensors.gyro_rate_hz=300", "sensors.gyro_rate_hz");
	expect_refusal("plant.step_s=0.005", "plant.step_s"); /* end stop unresolved */
	expect_refusal("topdrive.lag_s=0.0005", "topdrive.lag_s");
}

static void test_init_checks(void **state)
{
	(void)state;
	struct plant_params p;
	pf_params(&p);
	p.sim.step_s = 0.0007;
	static struct plant pl;
	char err[PLANT_ERR_MAX];
	assert_int_equal(plant_init(&pl, &p, err), -1);
	assert_non_null(strstr(err, "not a whole multiple"));
	p.sim.step_s = 0.0005;
	assert_int_equal(plant_init(&pl, &p, err), 0);
	assert_int_equal(plant_steps_per(&pl, 0.001), 2);
	assert_int_equal(plant_steps_per(&pl, 0.00075), -1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_are_physics),
		cmocka_unit_test(test_sim_ini_documents_every_key),
		cmocka_unit_test(test_sim_ini_is_defaults),
		cmocka_unit_test(test_overrides),
		cmocka_unit_test(test_refusals),
		cmocka_unit_test(test_init_checks),
	};
	tu_filter_from_env();
	return cmocka_run_group_tests(tests, NULL, NULL);
}
