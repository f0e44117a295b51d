/*
 * rt_cli.c - the daemons' shared command line and the argument helpers
 * every program uses (see rt_cli.h).
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <libgen.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rtloop/rt_cli.h"

/* The length of the valid UTF-8 sequence at p (at most avail bytes) that
 * prints: 2..4, or 0 (invalid, overlong, a surrogate, beyond U+10FFFF, or
 * a C1 control, U+0080..U+009F). */
static size_t utf8_printable(const unsigned char *p, size_t avail)
{
	size_t len;
	unsigned cp;
	if (p[0] >= 0xc2 && p[0] <= 0xdf) {
		len = 2;
		cp = p[0] & 0x1fu;
	} else if (p[0] >= 0xe0 && p[0] <= 0xef) {
		len = 3;
		cp = p[0] & 0x0fu;
	} else if (p[0] >= 0xf0 && p[0] <= 0xf4) {
		len = 4;
		cp = p[0] & 0x07u;
	} else {
		return 0;
	}
	if (avail < len)
		return 0;
	for (size_t i = 1; i < len; i++) {
		if ((p[i] & 0xc0) != 0x80)
			return 0;
		cp = cp << 6 | (p[i] & 0x3fu);
	}
	if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff)) ||
	    (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp <= 0x9f))
		return 0;
	return len;
}

const char *rt_cli_escape(char *dst, size_t n, const char *s, size_t max)
{
	static const char hex[] = "0123456789abcdef";
	const unsigned char *p = (const unsigned char *)s;
	size_t total = strlen(s), i = 0, o = 0;
	size_t room = n > 48 ? n - 48 : 0; /* the length note's share */
	while (i < total && i < max) {
		size_t u = p[i] >= 0x80 ? utf8_printable(p + i, total - i) : 0;
		if (u && i + u <= max && o + u <= room) {
			memcpy(dst + o, p + i, u);
			o += u;
			i += u;
		} else if (!u && p[i] >= 0x20 && p[i] < 0x7f && o + 1 <= room) {
			dst[o++] = (char)p[i++];
		} else if (!u && o + 4 <= room) {
			dst[o++] = '\\';
			dst[o++] = 'x';
			dst[o++] = hex[p[i] >> 4];
			dst[o++] = hex[p[i] & 15];
			i++;
		} else {
			break;
		}
	}
	if (n == 0)
		return dst;
	if (i < total)
		snprintf(dst + o, n - o, "... (%zu bytes)", total);
	else
		dst[o] = '\0';
	return dst;
}

const char *rt_cli_quote(char buf[RT_CLI_QUOTE_SIZE], const char *s)
{
	return rt_cli_escape(buf, RT_CLI_QUOTE_SIZE, s ? s : "(null)", RT_CLI_QUOTE_MAX);
}

void rt_cli_print(const char *prog, const char *msg)
{
	enum { MAX = 1024 };
	static char buf[4 * MAX + 48];
	fprintf(stderr, "%s: %s\n", prog, rt_cli_escape(buf, sizeof buf, msg, MAX));
}

void rt_cli_printf(const char *prog, const char *fmt, ...)
{
	static char msg[2048];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	rt_cli_print(prog, msg);
}

static const char *kind_of(mode_t m)
{
	return S_ISDIR(m)	     ? "a directory, not a file"
	       : S_ISFIFO(m)	     ? "a FIFO or pipe (reading it waits for a writer), not a file"
	       : S_ISCHR(m)	     ? "a character device, not a file"
	       : S_ISBLK(m)	     ? "a block device, not a file"
	       : S_ISSOCK(m)	     ? "a socket, not a file"
				     : "not a regular file";
}

int rt_cli_input(const char *prog, const char *what, const char *path)
{
	char q[RT_CLI_QUOTE_SIZE];
	if (!path || !*path) {
		fprintf(stderr, "%s: %s: an empty file name (name an existing file)\n", prog, what);
		return -1;
	}
	/* O_NONBLOCK: opening a FIFO must not wait for its writer */
	int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
	if (fd < 0) {
		int e = errno;
		fprintf(stderr, "%s: %s: cannot open: %s (%s%s)\n", prog, rt_cli_quote(q, path),
			strerror(e), what,
			e == ENOENT	    ? ": check the path"
			: e == EACCES	    ? ": check the file's permissions and the user running it"
			: e == ENAMETOOLONG ? ": a shorter path"
					    : "");
		return -1;
	}
	struct stat st;
	if (fstat(fd, &st) < 0) {
		int e = errno;
		fprintf(stderr, "%s: %s: cannot stat: %s (%s)\n", prog, rt_cli_quote(q, path),
			strerror(e), what);
		close(fd);
		return -1;
	}
	close(fd);
	if (!S_ISREG(st.st_mode)) {
		fprintf(stderr, "%s: %s: %s (%s: name a regular file)\n", prog, rt_cli_quote(q, path),
			kind_of(st.st_mode), what);
		return -1;
	}
	return 0;
}

int rt_cli_output(const char *prog, const char *what, const char *path)
{
	char q[RT_CLI_QUOTE_SIZE], qd[RT_CLI_QUOTE_SIZE];
	if (!path || !*path) {
		fprintf(stderr, "%s: %s: an empty file name (name the file to write)\n", prog, what);
		return -1;
	}
	struct stat st;
	if (stat(path, &st) == 0) {
		if (S_ISDIR(st.st_mode)) {
			fprintf(stderr, "%s: %s: cannot create: a directory, not a file (%s: name a "
					"file in it)\n",
				prog, rt_cli_quote(q, path), what);
			return -1;
		}
		if (access(path, W_OK) < 0) {
			fprintf(stderr, "%s: %s: cannot write: %s (%s)\n", prog, rt_cli_quote(q, path),
				strerror(errno), what);
			return -1;
		}
		return 0;
	}
	if (errno != ENOENT) {
		fprintf(stderr, "%s: %s: cannot create: %s (%s)\n", prog, rt_cli_quote(q, path),
			strerror(errno), what);
		return -1;
	}
	char *copy = strdup(path);
	if (!copy) {
		fprintf(stderr, "%s: out of memory\n", prog);
		return -1;
	}
	const char *dir = dirname(copy);
	int rc = 0;
	int ds = stat(dir, &st);
	int de = ds < 0 ? errno : 0;
	if (ds < 0 || !S_ISDIR(st.st_mode)) {
		fprintf(stderr, "%s: %s: cannot create: the directory %s %s (%s%s)\n", prog,
			rt_cli_quote(q, path), rt_cli_quote(qd, dir),
			ds == 0 ? "is not a directory" : de == ENOENT ? "does not exist" : strerror(de),
			what, ds < 0 && de == ENOENT ? ": create the directory first" : "");
		rc = -1;
	} else if (access(dir, W_OK | X_OK) < 0) {
		fprintf(stderr, "%s: %s: cannot create in %s: %s (%s)\n", prog, rt_cli_quote(q, path),
			rt_cli_quote(qd, dir), strerror(errno), what);
		rc = -1;
	}
	free(copy);
	return rc;
}

int rt_cli_getopt_error(const char *prog, int c, char **argv)
{
	char q[RT_CLI_QUOTE_SIZE], name[RT_CLI_QUOTE_MAX + 2];
	const char *arg = optind > 0 ? argv[optind - 1] : NULL;
	bool lng = arg && strncmp(arg, "--", 2) == 0;
	if (lng) {
		/* the option's name, without "=value" */
		size_t l = strcspn(arg, "=");
		if (l > sizeof name - 1)
			l = sizeof name - 1;
		memcpy(name, arg, l);
		name[l] = '\0';
	}
	if (c == ':') {
		if (lng)
			fprintf(stderr, "%s: option \"%s\" needs a value", prog, rt_cli_quote(q, name));
		else
			fprintf(stderr, "%s: option \"-%c\" needs a value", prog, optopt);
	} else if (lng && (optopt == 0 || !strchr(arg, '='))) {
		fprintf(stderr, "%s: unknown or ambiguous option \"%s\"", prog,
			rt_cli_quote(q, arg));
	} else if (lng) {
		fprintf(stderr, "%s: option \"%s\" takes no value", prog, rt_cli_quote(q, name));
	} else {
		char s[2] = { (char)optopt, 0 };
		fprintf(stderr, "%s: unknown option \"-%s\"", prog, optopt ? rt_cli_quote(q, s) : "?");
	}
	fprintf(stderr, " (see %s --help)\n", prog);
	return 2;
}

int rt_cli_once(const char *prog, const char *opt, const char **slot, const char *val)
{
	if (*slot) {
		char q1[RT_CLI_QUOTE_SIZE], q2[RT_CLI_QUOTE_SIZE];
		fprintf(stderr, "%s: %s given twice (\"%s\", then \"%s\"): give it once\n", prog, opt,
			rt_cli_quote(q1, *slot), rt_cli_quote(q2, val));
		return -1;
	}
	*slot = val;
	return 0;
}

int rt_cli_parse(int argc, char **argv, const char *prog, void (*usage)(FILE *f),
		 struct rt_cli *o)
{
	enum { OPT_SET = 256, OPT_DUMP };
	static const struct option opts[] = {
		{ "config", required_argument, NULL, 'c' },
		{ "set", required_argument, NULL, OPT_SET },
		{ "dump-config", no_argument, NULL, OPT_DUMP },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	memset(o, 0, sizeof *o);
	int c;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":c:h", opts, NULL)) != -1) {
		switch (c) {
		case 'c':
			if (rt_cli_once(prog, "-c", &o->config, optarg) < 0)
				return 2;
			break;
		case OPT_SET:
			if (o->nsets == RT_CLI_MAX_SETS) {
				fprintf(stderr, "%s: more than %d --set options\n", prog, RT_CLI_MAX_SETS);
				return 2;
			}
			o->sets[o->nsets++] = optarg;
			break;
		case OPT_DUMP: o->dump = true; break;
		case 'h': usage(stdout); return 0;
		default:
			rt_cli_getopt_error(prog, c, argv);
			usage(stderr); /* after the error's line: what the options are */
			return 2;
		}
	}
	if (optind < argc) {
		char q[RT_CLI_QUOTE_SIZE];
		fprintf(stderr, "%s: unexpected argument \"%s\" (see %s --help)\n", prog,
			rt_cli_quote(q, argv[optind]), prog);
		return 2;
	}
	if (!o->config && !o->dump) {
		fprintf(stderr, "%s: -c FILE is required (the rig's configuration, e.g. "
				"config/sim.ini; see %s --help)\n",
			prog, prog);
		return 2;
	}
	if (o->config && rt_cli_input(prog, "-c", o->config) < 0)
		return 2;
	return -1;
}
