/*
 * rigtune_help.c - rigtune's --help texts, one per verb, and the overview.
 *
 * Invariants
 *  - Every verb in rigtune.c has a text here; each names its options, its
 *    outputs and its exit codes.
 */
#include <stdio.h>
#include <string.h>

#include "tools/rigtune/rigtune_cli.h"

static const char overview[] =
	"usage: rigtune [VERB] [-c FILE] [--set SECTION.KEY=VALUE ...] [--wob N --rpm R] [--json]\n"
	"\n"
	"Linear analysis and controller design for the rig's down-hole feedback\n"
	"dF1 = K (s + zc)(omega1 - omega2,meas), with the telemetry hold and delays\n"
	"taken exactly (the paper's 2nd-order Padé shown beside).\n"
	"\n"
	"verbs:\n"
	"  (none)            linearisation, loop, margins of the configured design and a\n"
	"                    recommended (K, zc): maximum decay rate, gain margin >= 2\n"
	"  check K ZC        stable or not, margins and rightmost poles of one design\n"
	"  region            stabilising region in the (K, zc) plane (D-decomposition): CSV, PNG\n"
	"  envelope          stick-slip envelope over WOB x RPM: CSV, PNG\n"
	"  bode, nyquist     frequency response of a design, exact and Padé-2: CSV, PNG\n"
	"  margins           margins of any rational transfer function with a delay\n"
	"  paper             the paper's Table 1 with derived omega_n and its inconsistencies\n"
	"  help VERB         the options of a verb (also: rigtune VERB --help)\n"
	"\n"
	"common options:\n"
	"  -c, --config FILE     INI file (default: the built-in defaults)\n"
	"  --set SEC.KEY=VALUE   override a key (repeatable), e.g. --set telemetry.hold=true\n"
	"  --wob N, --rpm R      operating point (default: control.wob_setpoint_n and\n"
	"                        control.omega_setpoint_rad_s)\n"
	"  --json                machine-readable output on stdout\n"
	"\n"
	"Sign convention: negative feedback, 1 + L(s) = 0 with L = K (s + zc) G_p G_s G_a,\n"
	"which is PHYSICS.md's characteristic equation. Units: SI; K in N s^2/rad, zc in 1/s.\n"
	"Exit status: 0 ok, 1 failure or negative verdict (check: unstable; no verb: no\n"
	"design found), 2 usage or configuration error.\n";

static const char summary[] =
	"usage: rigtune [-c FILE] [--set ...] [--wob N --rpm R] [--json]\n"
	"               [--k-range LO:HI] [--zc-range LO:HI] [--grid N] [--gm-min G]\n"
	"\n"
	"Prints the linearisation at the operating point (tau0, a1, a2 per RPM and SI,\n"
	"poles, damping ratio, growth time), the loop's elements, the configured design's\n"
	"margins (exact and Padé-2) and closed-loop poles, and the recommended design:\n"
	"the (K, zc) in the search window with the largest closed-loop decay rate whose\n"
	"gain margin is at least G both ways (default 2 = 6 dB). With the telemetry hold\n"
	"on, the decay rate is the smaller of the exact-delay loop's and the exact\n"
	"sampled-data loop's (the ZOH model neglects the sampler's aliases).\n"
	"  --k-range, --zc-range   search window (default: K within +-J2/(2 a1),\n"
	"                          zc within +-10 omega_n)\n"
	"  --grid N                grid points per axis before the local search (41)\n"
	"JSON: the recommendation is recommended.exists, recommended.k_n_s2_per_rad and\n"
	"recommended.zc_per_s. Exit status 1 when no design meets the requirement.\n";

static const char check[] =
	"usage: rigtune check K ZC [-c FILE] [--set ...] [--wob N --rpm R] [--json]\n"
	"\n"
	"Stability (Nyquist, exact delays), gain/phase/delay margins (exact and Padé-2)\n"
	"and the rightmost closed-loop poles of the design K (N s^2/rad), ZC (1/s); with\n"
	"the telemetry hold on, also the exact sampled-data loop's poles.\n"
	"Exit status 0 when the closed loop is stable (by both models), 1 when it is not.\n";

static const char region[] =
	"usage: rigtune region [-c FILE] [--set ...] [--wob N --rpm R] [-o PREFIX] [--no-plot]\n"
	"                      [--k-range LO:HI] [--zc-range LO:HI] [--rows N] [--k K --zc ZC]\n"
	"                      [--json]\n"
	"\n"
	"D-decomposition of the (K, zc) plane: the boundary locus (s = j w) and, on N\n"
	"rows of constant zc (default 81), the intervals of K between crossings, each\n"
	"tested by a Nyquist count with the exact delays and joined into regions.\n"
	"Writes PREFIX.csv (intervals), PREFIX-locus.csv (boundary), PREFIX.png and\n"
	"PREFIX.gp (the gnuplot script). Default PREFIX: rigtune-region. The configured\n"
	"(or --k/--zc) and the recommended designs are marked.\n";

static const char envelope[] =
	"usage: rigtune envelope [-c FILE] [--set ...] [--wob-range LO:HI:N]\n"
	"                        [--rpm-range LO:HI:N] [--closed [--k K --zc ZC]]\n"
	"                        [-o PREFIX] [--no-plot] [--json]\n"
	"\n"
	"Growth rate of the linearised torsional mode over a WOB x RPM grid (default\n"
	"10:100:10 N and 50:600:12 RPM), stable or not, and the stability boundary RPM of\n"
	"each WOB. --closed: with the configured (or --k/--zc) feedback in the loop.\n"
	"Writes PREFIX.csv, PREFIX-boundary.csv, PREFIX.png, PREFIX.gp (default\n"
	"PREFIX: rigtune-envelope).\n";

static const char bode[] =
	"usage: rigtune bode|nyquist [-c FILE] [--set ...] [--wob N --rpm R] [--k K --zc ZC]\n"
	"                            [--w-range LO:HI] [-o PREFIX] [--no-plot] [--json]\n"
	"\n"
	"Frequency response of L(j w) = K (j w + zc) G(j w) with the exact hold and delays\n"
	"and with the paper's Padé-2, side by side. The design is --k/--zc, else the\n"
	"configured one, else (K = 0) the recommended one. Default range 0.02 to 20 omega_n.\n"
	"Writes PREFIX.csv, PREFIX.png, PREFIX.gp (default PREFIX: rigtune-bode or\n"
	"rigtune-nyquist).\n";

static const char margins[] =
	"usage: rigtune margins --num \"b0 b1 ...\" --den \"a0 a1 ...\" [--delay S] [--json]\n"
	"\n"
	"Gain, phase and delay margins of L(s) = num(s)/den(s) e^(-S s), coefficients in\n"
	"descending powers of s, negative feedback (1 + L = 0), stability by the Nyquist\n"
	"criterion counting the open-loop right-half-plane poles. Example:\n"
	"  rigtune margins --num 24 --den \"1 6 11 6\"   (GM 2.50 at 3.32 rad/s, PM 35.4 deg)\n";

static const char paper[] =
	"usage: rigtune paper [--json]\n"
	"\n"
	"The paper's Table 1, both columns and the bench as built, with omega_n derived\n"
	"from k_t and J2 beside the listed values, and each inconsistency stated.\n";

bool rt_help(const char *verb)
{
	const char *t = NULL;
	if (!verb)
		t = overview;
	else if (!strcmp(verb, "summary"))
		t = summary;
	else if (!strcmp(verb, "check"))
		t = check;
	else if (!strcmp(verb, "region"))
		t = region;
	else if (!strcmp(verb, "envelope"))
		t = envelope;
	else if (!strcmp(verb, "bode") || !strcmp(verb, "nyquist"))
		t = bode;
	else if (!strcmp(verb, "margins"))
		t = margins;
	else if (!strcmp(verb, "paper"))
		t = paper;
	if (!t)
		return false;
	fputs(t, stdout);
	return true;
}
