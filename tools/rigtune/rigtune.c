/*
 * rigtune.c - the rigtune program: command-line parsing and dispatch to
 * the verbs (rigtune_*.c); see rigtune_help.c for the user's view.
 *
 * Invariants
 *  - A hand-written parser (not getopt) so that negative numbers such as
 *    `rigtune check -1.6 -5.1` are positional arguments, not options.
 *  - Each verb accepts only the options that mean something to it; any
 *    other is a usage error (exit 2) naming the option and the verb.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rtloop/rt_cli.h"
#include "tools/rigtune/rigtune_cli.h"

/* Bounds of the operating point and of margins' delay (beyond 100 s the
 * frequency grid the delay needs outgrows memory). */
#define MAX_WOB_N 1e4
#define MAX_RPM 1e4
#define MAX_DELAY_S 100.0

enum {
	O_CFG = 1 << 0,    /* -c, --set, --wob, --rpm */
	O_JSON = 1 << 1,   /* --json */
	O_DESIGN = 1 << 2, /* --k, --zc */
	O_OUT = 1 << 3,    /* -o, --no-plot */
	O_WINDOW = 1 << 4, /* --k-range, --zc-range, --grid, --gm-min */
	O_ROWS = 1 << 5,   /* --rows */
	O_ENV = 1 << 6,    /* --wob-range, --rpm-range, --closed */
	O_W = 1 << 7,      /* --w-range */
	O_TF = 1 << 8,     /* --num, --den, --delay */
};

struct verb {
	const char *name;
	int (*run)(const struct rt_opts *);
	unsigned opts;
	int npos; /* positional arguments required */
};

static const struct verb verbs[] = {
	{ "summary", rt_summary, O_CFG | O_JSON | O_WINDOW, 0 },
	{ "check", rt_check, O_CFG | O_JSON, 2 },
	{ "region", rt_region, O_CFG | O_JSON | O_OUT | O_WINDOW | O_ROWS | O_DESIGN, 0 },
	{ "envelope", rt_envelope, O_CFG | O_JSON | O_OUT | O_ENV | O_DESIGN, 0 },
	{ "bode", rt_bode, O_CFG | O_JSON | O_OUT | O_DESIGN | O_W | O_WINDOW, 0 },
	{ "nyquist", rt_nyquist, O_CFG | O_JSON | O_OUT | O_DESIGN | O_W | O_WINDOW, 0 },
	{ "margins", rt_margins, O_TF | O_JSON, 0 },
	{ "paper", rt_paper, O_JSON, 0 },
};

struct opt {
	const char *lng;
	char shrt;
	unsigned group;
	bool arg;
};

static const struct opt opts[] = {
	{ "config", 'c', O_CFG, true },    { "set", 0, O_CFG, true },
	{ "wob", 0, O_CFG, true },         { "rpm", 0, O_CFG, true },
	{ "json", 0, O_JSON, false },      { "k", 0, O_DESIGN, true },
	{ "zc", 0, O_DESIGN, true },       { "output", 'o', O_OUT, true },
	{ "no-plot", 0, O_OUT, false },    { "k-range", 0, O_WINDOW, true },
	{ "zc-range", 0, O_WINDOW, true }, { "grid", 0, O_WINDOW, true },
	{ "gm-min", 0, O_WINDOW, true },   { "rows", 0, O_ROWS, true },
	{ "wob-range", 0, O_ENV, true },   { "rpm-range", 0, O_ENV, true },
	{ "closed", 0, O_ENV, false },     { "w-range", 0, O_W, true },
	{ "num", 0, O_TF, true },          { "den", 0, O_TF, true },
	{ "delay", 0, O_TF, true },        { "help", 'h', 0, false },
};

void rt_err(const char *fmt, ...)
{
	/* every message through one escape: nothing the user typed reaches the
	 * terminal raw or whole (rt_cli.h) */
	static char msg[2048];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	rt_cli_print("rigtune", msg);
}

static int parse_double(const char *name, const char *s, double *v)
{
	char *end;
	errno = 0;
	*v = strtod(s, &end);
	if (end == s || *end || errno == ERANGE || !isfinite(*v)) {
		char q[RT_CLI_QUOTE_SIZE];
		rt_err("--%s: expected a number, got \"%s\"", name, rt_cli_quote(q, s));
		return -1;
	}
	return 0;
}

static int parse_int(const char *name, const char *s, int lo, int hi, int *v)
{
	double d;
	if (parse_double(name, s, &d) < 0)
		return -1;
	if (d != floor(d) || d < lo || d > hi) {
		char q[RT_CLI_QUOTE_SIZE];
		rt_err("--%s: expected a whole number from %d to %d, got \"%s\"", name, lo, hi,
		       rt_cli_quote(q, s));
		return -1;
	}
	*v = (int)d;
	return 0;
}

/* A number in (0, hi], in unit. */
static int parse_positive(const char *name, const char *s, double hi, const char *unit, double *v)
{
	if (parse_double(name, s, v) < 0)
		return -1;
	if (!(*v > 0 && *v <= hi)) {
		char q[RT_CLI_QUOTE_SIZE];
		rt_err("--%s: expected a number in (0, %g] %s, got \"%s\"", name, hi, unit,
		       rt_cli_quote(q, s));
		return -1;
	}
	return 0;
}

/* "LO:HI" or, when steps, "LO:HI:N". */
static int parse_range(const char *name, const char *s, bool steps, struct rt_range *r)
{
	char buf[128];
	if (strlen(s) >= sizeof buf)
		goto bad;
	strcpy(buf, s);
	char *a = buf, *b = strchr(a, ':'), *c = NULL;
	if (!b)
		goto bad;
	*b++ = '\0';
	if (steps && (c = strchr(b, ':')))
		*c++ = '\0';
	if (parse_double(name, a, &r->lo) < 0 || parse_double(name, b, &r->hi) < 0)
		return -1;
	r->n = 0;
	if (c && parse_int(name, c, 1, 10000, &r->n) < 0)
		return -1;
	char q[RT_CLI_QUOTE_SIZE];
	if (!(r->lo < r->hi)) {
		rt_err("--%s: the range must have LO < HI, got \"%s\"", name, rt_cli_quote(q, s));
		return -1;
	}
	r->set = true;
	return 0;
bad:
	rt_err("--%s: expected LO:HI%s, got \"%s\"", name, steps ? "[:N]" : "", rt_cli_quote(q, s));
	return -1;
}

static int apply(struct rt_opts *o, const struct opt *op, const char *val)
{
	const char *n = op->lng;
	if (!strcmp(n, "json")) {
		o->json = true;
	} else if (!strcmp(n, "no-plot")) {
		o->no_plot = true;
	} else if (!strcmp(n, "closed")) {
		o->closed = true;
	} else if (!strcmp(n, "config")) {
		o->config = val;
	} else if (!strcmp(n, "set")) {
		if (o->nsets == RT_MAX_SETS) {
			rt_err("--set: at most %d overrides", RT_MAX_SETS);
			return -1;
		}
		o->sets[o->nsets++] = val;
	} else if (!strcmp(n, "wob")) {
		o->have_wob = true;
		return parse_positive(n, val, MAX_WOB_N, "N", &o->wob_n);
	} else if (!strcmp(n, "rpm")) {
		o->have_rpm = true;
		return parse_positive(n, val, MAX_RPM, "RPM", &o->rpm);
	} else if (!strcmp(n, "k")) {
		o->have_k = true;
		return parse_double(n, val, &o->k);
	} else if (!strcmp(n, "zc")) {
		o->have_zc = true;
		return parse_double(n, val, &o->zc);
	} else if (!strcmp(n, "output")) {
		if (!*val) {
			rt_err("-o: an empty prefix (the files are PREFIX.csv, PREFIX.png, PREFIX.gp)");
			return -1;
		}
		o->out = val;
	} else if (!strcmp(n, "k-range")) {
		return parse_range(n, val, false, &o->k_range);
	} else if (!strcmp(n, "zc-range")) {
		return parse_range(n, val, false, &o->zc_range);
	} else if (!strcmp(n, "wob-range")) {
		return parse_range(n, val, true, &o->wob_range);
	} else if (!strcmp(n, "rpm-range")) {
		return parse_range(n, val, true, &o->rpm_range);
	} else if (!strcmp(n, "w-range")) {
		if (parse_range(n, val, false, &o->w_range) < 0)
			return -1;
		if (!(o->w_range.lo > 0)) {
			char q[RT_CLI_QUOTE_SIZE];
			rt_err("--w-range: frequencies must be positive, got \"%s\"", rt_cli_quote(q, val));
			return -1;
		}
	} else if (!strcmp(n, "grid")) {
		return parse_int(n, val, 3, 1001, &o->grid);
	} else if (!strcmp(n, "rows")) {
		return parse_int(n, val, 2, 10001, &o->rows);
	} else if (!strcmp(n, "gm-min")) {
		if (parse_double(n, val, &o->gm_min) < 0)
			return -1;
		if (!(o->gm_min >= 1.0)) {
			rt_err("--gm-min: a gain margin factor is at least 1, got \"%s\"", val);
			return -1;
		}
	} else if (!strcmp(n, "num")) {
		o->num = val;
	} else if (!strcmp(n, "den")) {
		o->den = val;
	} else if (!strcmp(n, "delay")) {
		if (parse_double(n, val, &o->delay_s) < 0)
			return -1;
		if (!(o->delay_s >= 0 && o->delay_s <= MAX_DELAY_S)) {
			char q[RT_CLI_QUOTE_SIZE];
			rt_err("--delay: expected a delay in [0, %g] s, got \"%s\"", MAX_DELAY_S,
			       rt_cli_quote(q, val));
			return -1;
		}
	}
	return 0;
}

static const struct opt *find_opt(const char *arg, const char **inline_val)
{
	*inline_val = NULL;
	for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++) {
		const struct opt *op = &opts[i];
		if (arg[1] == '-') {
			const size_t l = strlen(op->lng);
			if (!strncmp(arg + 2, op->lng, l) &&
			    (arg[2 + l] == '\0' || arg[2 + l] == '=')) {
				if (arg[2 + l] == '=')
					*inline_val = arg + 3 + l;
				return op;
			}
		} else if (op->shrt && arg[1] == op->shrt && arg[2] == '\0') {
			return op;
		}
	}
	return NULL;
}

/* An argument that is an option (not a negative number or "-"). */
static bool is_option(const char *a)
{
	if (a[0] != '-' || a[1] == '\0')
		return false;
	return !(a[1] == '.' || (a[1] >= '0' && a[1] <= '9'));
}

static int parse(int argc, char **argv, struct rt_opts *o, unsigned *seen)
{
	const char *given[sizeof opts / sizeof opts[0]] = { 0 }; /* single-valued options */
	char q[RT_CLI_QUOTE_SIZE];
	*seen = 0;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		if (!strcmp(a, "--")) {
			for (i++; i < argc; i++) {
				if (o->npos == RT_MAX_POS) {
					rt_err("too many arguments (\"%s\")", rt_cli_quote(q, argv[i]));
					return -1;
				}
				o->pos[o->npos++] = argv[i];
			}
			break;
		}
		if (!is_option(a)) {
			if (!o->verb && o->npos == 0 && strcmp(a, "help") != 0) {
				for (size_t v = 0; v < sizeof verbs / sizeof verbs[0]; v++)
					if (!strcmp(a, verbs[v].name))
						o->verb = verbs[v].name;
				if (o->verb)
					continue;
			}
			if (o->npos == RT_MAX_POS) {
				rt_err("too many arguments (\"%s\")", rt_cli_quote(q, a));
				return -1;
			}
			o->pos[o->npos++] = a;
			continue;
		}
		const char *val;
		const struct opt *op = find_opt(a, &val);
		if (!op) {
			rt_err("unknown option \"%s\" (see rigtune --help)", rt_cli_quote(q, a));
			return -1;
		}
		if (!op->group) {
			o->help = true;
			continue;
		}
		*seen |= op->group;
		if (op->arg && !val) {
			if (i + 1 >= argc) {
				rt_err("--%s needs a value", op->lng);
				return -1;
			}
			val = argv[++i];
		} else if (!op->arg && val) {
			rt_err("--%s takes no value", op->lng);
			return -1;
		}
		if (op->arg && strcmp(op->lng, "set") != 0) {
			char opt[32];
			snprintf(opt, sizeof opt, "--%s", op->lng);
			if (rt_cli_once("rigtune", opt, &given[op - opts], val) < 0)
				return -1;
		}
		if (apply(o, op, val) < 0)
			return -1;
	}
	return 0;
}

int main(int argc, char **argv)
{
	struct rt_opts o = { .gm_min = 2.0 };
	unsigned seen;
	if (parse(argc, argv, &o, &seen) < 0)
		return RT_USAGE;
	/* "rigtune help [VERB]" */
	if (!o.verb && o.npos >= 1 && !strcmp(o.pos[0], "help")) {
		if (!rt_help(o.npos >= 2 ? o.pos[1] : NULL)) {
			char q[RT_CLI_QUOTE_SIZE];
			rt_err("no such verb \"%s\" (see rigtune --help)", rt_cli_quote(q, o.pos[1]));
			return RT_USAGE;
		}
		return rt_finish(RT_OK);
	}
	if (o.help) {
		rt_help(o.verb);
		return rt_finish(RT_OK);
	}
	if (!o.verb) {
		if (o.npos > 0) {
			char q[RT_CLI_QUOTE_SIZE];
			rt_err("unknown verb \"%s\" (see rigtune --help)", rt_cli_quote(q, o.pos[0]));
			return RT_USAGE;
		}
		o.verb = "summary";
	}
	const struct verb *v = NULL;
	for (size_t i = 0; i < sizeof verbs / sizeof verbs[0]; i++)
		if (!strcmp(o.verb, verbs[i].name))
			v = &verbs[i];
	if (seen & ~v->opts) {
		for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++)
			if (opts[i].group & seen & ~v->opts) {
				rt_err("%s: option --%s does not apply (see rigtune %s --help)",
				       v->name, opts[i].lng, v->name);
				break;
			}
		return RT_USAGE;
	}
	if (o.npos != v->npos) {
		rt_err("%s: expected %d argument%s, got %d (see rigtune %s --help)", v->name,
		       v->npos, v->npos == 1 ? "" : "s", o.npos, v->name);
		return RT_USAGE;
	}
	if (o.config && rt_cli_input("rigtune", "-c", o.config) < 0)
		return RT_USAGE;
	if ((v->opts & O_OUT) && o.out) {
		/* the files' directory judged before the analysis runs */
		char csv[1024];
		if (snprintf(csv, sizeof csv, "%s.csv", o.out) >= (int)sizeof csv) {
			char q[RT_CLI_QUOTE_SIZE];
			rt_err("-o \"%s\": a prefix this long makes no file name", rt_cli_quote(q, o.out));
			return RT_FAIL;
		}
		if (rt_cli_output("rigtune", "-o", csv) < 0)
			return RT_FAIL;
	}
	return rt_finish(v->run(&o));
}
