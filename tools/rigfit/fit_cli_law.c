/*
 * fit_cli_law.c - `rigfit PLATEAUS.csv` and `rigfit --recording RUN.csv`:
 * options, reading (plateau table, or a recording segmented into
 * plateaus), screening, the law fit and its report.
 *
 * Invariants: the report is printed only for a fit that succeeded; every
 * dropped plateau is listed with its reason whether the fit succeeds or
 * not; a plateau table's plateaus are judged steady by their bit-speed std
 * (the limit --recording's blocks have, --speed-tol), and when unsteady
 * ones were dropped stderr says so, with the likely cause (a spring
 * coupling) and its fix, whether the fit succeeds (a warning) or not (the
 * refusal's last lines); a table whose header records a spring coupling
 * is always warned about; the plot's path is judged before any work (exit
 * 1 when it cannot be written), and a plot that still cannot be made (no
 * gnuplot) leaves the report complete but makes the exit status 1 (a file
 * the user asked for was not written).
 */
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/rt_cli.h"
#include "tools/rigfit/fit_cli.h"
#include "tools/rigfit/fit_report.h"
#include "tools/rigfit/fit_segment.h"
#include "tools/rigfit/fit_verbs.h"
#include "tools/rigsim/offline_plateaus.h"

static void usage(FILE *f)
{
	fputs("usage: rigfit PLATEAUS.csv [options]\n"
	      "       rigfit --recording RUN.csv [options]\n"
	      "       rigfit severity RUN.csv [options]   (see rigfit severity --help)\n"
	      "       rigfit decay RUN.csv [options]      (see rigfit decay --help)\n"
	      "\n"
	      "Fits the rock-bit law tau = mu F^a RPM^b (1 - exp(-RPM/RPM0)) to steady plateaus\n"
	      "(F: WOB in N, RPM: bit speed, tau: TOB in N·m) by weighted nonlinear least squares\n"
	      "(GSL trust region) started from the log-linear fit; prints mu, a, b with standard\n"
	      "errors and 95% intervals, R², RMS residual, residuals and the [rock] INI snippet.\n"
	      "\n"
	      "  PLATEAUS.csv       a plateau table (rigsim --offline ... --plateaus FILE, rtctl sweep)\n"
	      "  --recording        the file is a raw sweep recording (rigsim --offline --out):\n"
	      "                     steady plateaus are found first (and listed with the reasons)\n"
	      "  --json             print the result as JSON\n"
	      "  --png FILE         residual plot (needs gnuplot)\n"
	      "  -c FILE            configuration: its [rock] rpm0 and, for comparison, mu, a, b\n"
	      "  --set S.K=V        override a key of -c (repeatable)\n"
	      "  --rpm0 RPM         smoothing speed RPM0 (default: -c's rock.rpm0, else 5 RPM;\n"
	      "                     0 leaves the smoothing out)\n"
	      "  --fit-rpm0         fit RPM0 too (needs plateaus below 3 RPM0)\n"
	      "  --unweighted       equal weights (default: 1/sigma^2, sigma = tob_std/sqrt(n))\n"
	      "  --min-wob N        drop plateaus at or below this WOB (default 1 N: off bottom)\n"
	      "  --min-rpm RPM      drop plateaus slower than this (default 10 RPM: near zero)\n"
	      "  --map L=C          read quantity L (name with unit, e.g. omega2_rpm) from column C\n"
	      "  --truth            recording: the model's true columns instead of the sensors'\n"
	      "  --block S          recording: steadiness block (default 0.5 s)\n"
	      "  --speed-tol F      largest bit-speed std / mean (floor 10 RPM) over a plateau of\n"
	      "                     the table, or over a block of a recording (0.02): an\n"
	      "                     unsteady plateau (stick-slip) is dropped\n"
	      "  --wob-tol F        recording: largest WOB std / mean in a block (0.05)\n"
	      "  --min-plateau S    recording: shortest plateau kept, after guards (2 s)\n"
	      "\n"
	      "Plateau table columns: wob_n, omega2_rad_s, tob_nm; optional plateau, complete,\n"
	      "tob_std_nm, n_load, omega2_std_rad_s (without it steadiness is not judged: a\n"
	      "warning), wob_std_n. A header line \"# plant.coupling = spring\" (rigsim writes\n"
	      "it) is warned about: sweep with the rigid coupling. Recording columns: t_s and\n"
	      "omega2_meas_rad_s, wob_meas_n, tob_meas_nm (with --truth omega2_rad_s, wob_n, tob_nm).\n"
	      "Exit status: 0 fitted, 1 fit failed, too few usable (steady) plateaus or an output\n"
	      "that cannot be written (judged before any work), 2 usage or input error.\n",
	      f);
}

struct law_opts {
	struct fit_common c;
	bool recording;
	double rpm0;             /* NaN: from the config or the default */
	struct fit_law_opts fit;
	struct fit_screen_opts screen;
	struct fit_seg_opts seg;
};

static int parse(int argc, char **argv, struct law_opts *L, const char **path)
{
	enum { O_REC = 1, O_RPM0, O_FIT_RPM0, O_UNW, O_MINWOB, O_MINRPM, O_BLOCK, O_STOL, O_WTOL,
	       O_MINPL };
	static const struct option opts[] = {
		FIT_COMMON_LONGOPTS,
		{ "recording", no_argument, NULL, O_REC },
		{ "rpm0", required_argument, NULL, O_RPM0 },
		{ "fit-rpm0", no_argument, NULL, O_FIT_RPM0 },
		{ "unweighted", no_argument, NULL, O_UNW },
		{ "min-wob", required_argument, NULL, O_MINWOB },
		{ "min-rpm", required_argument, NULL, O_MINRPM },
		{ "block", required_argument, NULL, O_BLOCK },
		{ "speed-tol", required_argument, NULL, O_STOL },
		{ "wob-tol", required_argument, NULL, O_WTOL },
		{ "min-plateau", required_argument, NULL, O_MINPL },
		{ NULL, 0, NULL, 0 },
	};
	int c, r = 0;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:h", opts, NULL)) != -1) {
		int h = fit_common_opt(&L->c, c, optarg);
		if (h < 0)
			return FIT_EXIT_USAGE;
		if (h)
			continue;
		switch (c) {
		case 'h': usage(stdout); return -1;
		case O_REC: L->recording = true; break;
		case O_RPM0: r = fit_cli_number("--rpm0", optarg, 0, 1e4, &L->rpm0); break;
		case O_FIT_RPM0: L->fit.fit_rpm0 = true; break;
		case O_UNW: L->fit.weighted = false; break;
		case O_MINWOB: r = fit_cli_number("--min-wob", optarg, 0, 1e6, &L->screen.wob_min_n); break;
		case O_MINRPM: r = fit_cli_number("--min-rpm", optarg, 0, 1e5, &L->screen.rpm_min); break;
		case O_BLOCK: r = fit_cli_number("--block", optarg, 1e-6, 3600, &L->seg.block_s); break;
		case O_STOL: r = fit_cli_number("--speed-tol", optarg, 1e-6, 1, &L->seg.speed_tol); break;
		case O_WTOL: r = fit_cli_number("--wob-tol", optarg, 1e-6, 1, &L->seg.wob_tol); break;
		case O_MINPL: r = fit_cli_number("--min-plateau", optarg, 0, 1e5, &L->seg.min_s); break;
		default: return rt_cli_getopt_error("rigfit", c, argv);
		}
		if (r < 0)
			return FIT_EXIT_USAGE;
	}
	if (optind != argc - 1) {
		fprintf(stderr, "rigfit: %s (see rigfit --help)\n",
			optind >= argc ? "expected a plateau table or --recording RUN.csv"
				       : "expected one file");
		return FIT_EXIT_USAGE;
	}
	*path = argv[optind];
	return 0;
}

/* Reads the plateau table or segments the recording into *p; a table's
 * recorded coupling goes to coupling ("" when its header has none). */
static int plateaus(const struct law_opts *L, const char *path, struct fit_plateau **p,
		    size_t *n, char *columns, size_t ncol, char *coupling, size_t ncoupling)
{
	static const struct fit_col tcols[] = {
		{ FQ_WOB, "wob_n", true, false },	  { FQ_OMEGA2, "omega2_rad_s", true, false },
		{ FQ_TOB, "tob_nm", true, false },	  { FQ_PLATEAU, "plateau", false, false },
		{ FQ_COMPLETE, "complete", false, false }, { FQ_TOB_STD, "tob_std_nm", false, false },
		{ FQ_N_LOAD, "n_load", false, false },	  { FQ_OMEGA2_STD, "omega2_std_rad_s", false, false },
		{ FQ_WOB_STD, "wob_std_n", false, false },	  { FQ_N_OMEGA2, "n_omega2", false, false },
	};
	const struct fit_col rcols[] = {
		{ FQ_T, "t_s", true, false },
		{ FQ_OMEGA2, L->c.truth ? "omega2_rad_s" : "omega2_meas_rad_s", true, false },
		{ FQ_WOB, L->c.truth ? "wob_n" : "wob_meas_n", true, false },
		{ FQ_TOB, L->c.truth ? "tob_nm" : "tob_meas_nm", true, false },
	};
	const struct fit_col *cols = L->recording ? rcols : tcols;
	size_t nc = L->recording ? sizeof rcols / sizeof rcols[0] : sizeof tcols / sizeof tcols[0];
	struct fit_csv t;
	int rc = fit_cli_read(&L->c, L->recording ? "--recording" : "plateau table", path, cols, nc,
			      &t);
	if (rc)
		return rc;
	FILE *cf = fmemopen(columns, ncol, "w");
	if (cf) {
		fit_cli_columns(cf, &L->c, cols, nc, &t);
		if (fclose(cf) != 0)
			columns[0] = '\0';
	}
	columns[ncol - 1] = '\0';
	coupling[0] = '\0'; /* stays empty when the header does not record it */
	if (!L->recording)
		(void)fit_csv_preamble_value(&t, PLATEAU_CSV_COUPLING_KEY, coupling, ncoupling);
	char err[FIT_ERR_MAX];
	if (L->recording) {
		struct fit_seg_in in = { .t_s = t.col[0], .omega2_rad_s = t.col[1], .wob_n = t.col[2],
					 .tob_nm = t.col[3], .line = t.line, .n = t.nrows,
					 .path = path };
		rc = fit_segment(&in, &L->seg, p, n, err) < 0 ? FIT_EXIT_USAGE : 0;
	} else {
		struct fit_plateau_cols pc = { t.col[0], t.col[1], t.col[2], t.col[3], t.col[4],
					       t.col[5], t.col[6], t.col[7], t.col[8], t.col[9] };
		*n = t.nrows;
		rc = fit_plateaus_from_table(&pc, t.line, t.nrows, p) < 0 ? FIT_EXIT_FAIL : 0;
		snprintf(err, sizeof err, "out of memory");
	}
	if (rc)
		rt_cli_print("rigfit", err);
	fit_csv_free(&t);
	return rc;
}

/* The likely cause of unsteady plateaus and its fix, for the warning and
 * the refusal: coupling is what the table's header records ("" none). */
static void print_unsteady_cause(const char *coupling)
{
	static const char fix[] = "sweep with the rigid coupling (--set plant.coupling=rigid on the "
				  "emulated rig, the spring swapped for the rigid coupling on the "
				  "hardware rig)";
	if (!strcmp(coupling, "spring"))
		fprintf(stderr, "rigfit:   the bit stick-slipped on them: the table's header records "
			"plant.coupling = spring, and a sweep through the torsion spring stick-slips; "
			"%s\n", fix);
	else if (*coupling)
		fprintf(stderr, "rigfit:   the table's header records plant.coupling = %s: check that "
			"the rig was swept with the rigid coupling, or raise --speed-tol if the limit "
			"is tighter than the rig's speed ripple\n", coupling);
	else
		fprintf(stderr, "rigfit:   the bit stick-slipped on them, as it does through a spring "
			"coupling: %s\n", fix);
}

static void print_dropped(const struct fit_plateau *p, size_t n, bool rec)
{
	for (size_t i = 0; i < n; i++)
		if (!p[i].kept) {
			if (rec)
				fprintf(stderr, "rigfit:   dropped %.3f-%.3f s: %s\n", p[i].t_begin_s,
					p[i].t_end_s, p[i].why);
			else
				fprintf(stderr, "rigfit:   dropped plateau %d (line %d): %s\n", p[i].id,
					p[i].line, p[i].why);
		}
}

int fit_cli_law(int argc, char **argv)
{
	struct law_opts L = { .rpm0 = NAN, .fit = { .weighted = true },
			      .screen = { .wob_min_n = FIT_WOB_MIN_N, .rpm_min = FIT_RPM_MIN },
			      .seg = FIT_SEG_DEFAULTS };
	fit_map_init(&L.c.map);
	const char *path = NULL;
	int rc = parse(argc, argv, &L, &path);
	if (rc)
		return rc < 0 ? 0 : rc;
	static struct offline_config cfg;
	bool have_cfg;
	if ((rc = fit_cli_prepare(&L.c, L.recording ? "--recording" : "plateau table", path, &cfg,
				  &have_cfg)))
		return rc;
	const char *rpm0_from = "PHYSICS.md default";
	L.fit.rpm0_rpm = 5;
	if (isfinite(L.rpm0)) {
		L.fit.rpm0_rpm = L.rpm0;
		rpm0_from = "--rpm0";
	} else if (have_cfg) {
		L.fit.rpm0_rpm = cfg.plant.rock.rpm0_rpm;
		rpm0_from = "rock.rpm0 of the configuration";
	}
	struct fit_plateau *p = NULL;
	size_t n = 0;
	char columns[512], coupling[64];
	if ((rc = plateaus(&L, path, &p, &n, columns, sizeof columns, coupling, sizeof coupling)))
		return rc;
	/* a table's plateaus are judged by the limit of the recording's blocks;
	 * a recording's stretches were judged block by block when found */
	L.screen.speed_tol = L.recording ? 0 : L.seg.speed_tol;
	size_t kept = fit_plateaus_screen(p, n, &L.screen);
	struct fit_law_point *pt = malloc((kept ? kept : 1) * sizeof *pt);
	double *fitted = malloc((kept ? kept : 1) * sizeof *fitted);
	if (!pt || !fitted) {
		fputs("rigfit: out of memory\n", stderr);
		rc = FIT_EXIT_FAIL;
		goto out;
	}
	bool weighted;
	const char *why_unw = "--unweighted";
	size_t m = fit_plateaus_points(p, n, pt, &weighted, &why_unw);
	if (!L.fit.weighted) {
		weighted = false;
		why_unw = "--unweighted";
	}
	L.fit.weighted = weighted;
	size_t unsteady = 0, unjudged = 0;
	for (size_t i = 0; i < n; i++) {
		unsteady += p[i].unsteady;
		unjudged += p[i].unjudged;
	}
	if (unjudged)
		fprintf(stderr, "rigfit: warning: %s: %zu kept plateaus have no omega2_std_rad_s: "
			"their steadiness is not judged (a stick-slipping plateau would be fitted as "
			"steady); write the table with rigsim --plateaus or rtctl sweep\n", path,
			unjudged);
	struct fit_law_result r;
	char err[FIT_ERR_MAX];
	if (fit_law(pt, m, &L.fit, &r, fitted, err) < 0) {
		/* the prefix only when the unsteady ones left too few for the
		 * parameters and a residual variance (fit_law's count rule), not
		 * on a fit that failed for another reason */
		const bool few = m < (L.fit.fit_rpm0 ? 4u : 3u) + 1;
		fprintf(stderr, "rigfit: %s: %s%s\n", path,
			unsteady && few ? "too few steady plateaus: " : "", err);
		fprintf(stderr, "rigfit: %zu of %zu %s kept:\n", m, n,
			L.recording ? "stretches" : "plateaus");
		print_dropped(p, n, L.recording);
		if (unsteady) {
			fprintf(stderr, "rigfit: %zu of the %zu plateaus were unsteady (bit speed std "
				"above %g%% of its mean, --speed-tol):\n", unsteady, n,
				100 * L.screen.speed_tol);
			print_unsteady_cause(coupling);
		}
		rc = FIT_EXIT_FAIL;
		goto out;
	}
	if (unsteady) {
		fprintf(stderr, "rigfit: warning: %s: %zu of %zu plateaus dropped as unsteady (bit "
			"speed std above %g%% of its mean), the law is fitted to the %zu plateaus "
			"kept:\n", path, unsteady, n, 100 * L.screen.speed_tol, m);
		print_unsteady_cause(coupling);
	} else if (!strcmp(coupling, "spring")) {
		fprintf(stderr, "rigfit: warning: %s: its header records plant.coupling = spring: "
			"every plateau kept was judged steady, but the law is identified through the "
			"rigid coupling (PHYSICS.md); sweep with the rigid coupling (--set "
			"plant.coupling=rigid on the emulated rig, the spring swapped for the rigid "
			"coupling on the hardware rig)\n", path);
	}
	struct fit_law_report R = {
		.source = path, .recording = L.recording, .columns = columns, .p = p, .np = n,
		.pt = pt, .fitted_nm = fitted, .npts = m, .r = &r, .o = &L.fit,
		.weighted = weighted, .why_unweighted = why_unw, .screen = &L.screen,
		.have_config = have_cfg, .config_path = L.c.config, .rpm0_from = rpm0_from,
		.coupling = coupling, .unsteady = unsteady, .unjudged = unjudged,
	};
	if (have_cfg) {
		R.config[FIT_MU] = cfg.plant.rock.mu;
		R.config[FIT_A] = cfg.plant.rock.a;
		R.config[FIT_B] = cfg.plant.rock.b;
		R.config[FIT_RPM0] = cfg.plant.rock.rpm0_rpm;
	}
	if (L.c.json)
		fit_report_law_json(stdout, &R);
	else
		fit_report_law_text(stdout, &R);
	int plot_rc = 0;
	if (L.c.png) {
		if (fit_report_law_plot(L.c.png, &R, err) < 0) {
			rt_cli_print("rigfit", err);
			plot_rc = FIT_EXIT_FAIL;
		} else if (!L.c.json) {
			printf("\nresidual plot: %s\n", L.c.png);
		}
	}
	rc = fit_cli_finish();
	if (!rc)
		rc = plot_rc;
out:
	free(p);
	free(pt);
	free(fitted);
	return rc;
}
