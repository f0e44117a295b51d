/*
 * json_min.c - strict JSON validation and dotted-path lookup for tests
 * (json_min.h).
 *
 * Invariants
 *  - skip_value() accepts exactly the JSON grammar (numbers per RFC 8259:
 *    no leading zeros, no bare '.', no NaN/Infinity) and returns NULL on
 *    anything else.
 */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>

#include "tests/rigtune/json_min.h"

static const char *ws(const char *p)
{
	while (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t')
		p++;
	return p;
}

static const char *skip_string(const char *p)
{
	if (*p != '"')
		return NULL;
	for (p++; *p && *p != '"'; p++) {
		if ((unsigned char)*p < 0x20)
			return NULL;
		if (*p == '\\') {
			p++;
			if (*p == 'u') {
				for (int i = 1; i <= 4; i++)
					if (!isxdigit((unsigned char)p[i]))
						return NULL;
				p += 4;
			} else if (!*p || !strchr("\"\\/bfnrt", *p)) {
				return NULL;
			}
		}
	}
	return *p == '"' ? p + 1 : NULL;
}

static const char *skip_number(const char *p)
{
	if (*p == '-')
		p++;
	if (*p == '0')
		p++;
	else if (*p >= '1' && *p <= '9')
		while (isdigit((unsigned char)*p))
			p++;
	else
		return NULL;
	if (*p == '.') {
		p++;
		if (!isdigit((unsigned char)*p))
			return NULL;
		while (isdigit((unsigned char)*p))
			p++;
	}
	if (*p == 'e' || *p == 'E') {
		p++;
		if (*p == '+' || *p == '-')
			p++;
		if (!isdigit((unsigned char)*p))
			return NULL;
		while (isdigit((unsigned char)*p))
			p++;
	}
	return p;
}

static const char *skip_value(const char *p, int depth);

static const char *skip_container(const char *p, int depth, char open, char close)
{
	if (depth > JSON_MIN_DEPTH || *p != open)
		return NULL;
	p = ws(p + 1);
	if (*p == close)
		return p + 1;
	for (;;) {
		if (open == '{') {
			p = skip_string(p);
			if (!p)
				return NULL;
			p = ws(p);
			if (*p != ':')
				return NULL;
			p = ws(p + 1);
		}
		p = skip_value(p, depth + 1);
		if (!p)
			return NULL;
		p = ws(p);
		if (*p == close)
			return p + 1;
		if (*p != ',')
			return NULL;
		p = ws(p + 1);
	}
}

static const char *skip_value(const char *p, int depth)
{
	p = ws(p);
	switch (*p) {
	case '{':
		return skip_container(p, depth, '{', '}');
	case '[':
		return skip_container(p, depth, '[', ']');
	case '"':
		return skip_string(p);
	case 't':
		return strncmp(p, "true", 4) ? NULL : p + 4;
	case 'f':
		return strncmp(p, "false", 5) ? NULL : p + 5;
	case 'n':
		return strncmp(p, "null", 4) ? NULL : p + 4;
	default:
		return skip_number(p);
	}
}

bool json_valid(const char *text)
{
	const char *e = skip_value(text, 0);
	return e && *ws(e) == '\0';
}

/* The value at path inside the value at p, or NULL. */
static const char *find(const char *p, const char *path)
{
	p = ws(p);
	if (!*path)
		return p;
	const char *dot = strchr(path, '.');
	const size_t len = dot ? (size_t)(dot - path) : strlen(path);
	const char *rest = dot ? dot + 1 : path + len;
	if (*p == '{') {
		p = ws(p + 1);
		while (*p == '"') {
			const char *k = p + 1, *ke = skip_string(p);
			if (!ke)
				return NULL;
			const bool match = (size_t)(ke - 1 - k) == len && !strncmp(k, path, len);
			p = ws(ke);
			if (*p != ':')
				return NULL;
			p = ws(p + 1);
			if (match)
				return find(p, rest);
			p = skip_value(p, 1);
			if (!p)
				return NULL;
			p = ws(p);
			if (*p == ',')
				p = ws(p + 1);
		}
		return NULL;
	}
	if (*p == '[') {
		char *end;
		const long idx = strtol(path, &end, 10);
		if (end != path + len || idx < 0)
			return NULL;
		p = ws(p + 1);
		for (long i = 0; *p && *p != ']'; i++) {
			if (i == idx)
				return find(p, rest);
			p = skip_value(p, 1);
			if (!p)
				return NULL;
			p = ws(p);
			if (*p == ',')
				p = ws(p + 1);
		}
	}
	return NULL;
}

bool json_number(const char *text, const char *path, double *v)
{
	const char *p = find(text, path);
	if (!p || !skip_number(p))
		return false;
	*v = strtod(p, NULL);
	return true;
}

bool json_bool(const char *text, const char *path, bool *v)
{
	const char *p = find(text, path);
	if (!p)
		return false;
	if (!strncmp(p, "true", 4))
		*v = true;
	else if (!strncmp(p, "false", 5))
		*v = false;
	else
		return false;
	return true;
}

bool json_is_null(const char *text, const char *path)
{
	const char *p = find(text, path);
	return p && !strncmp(p, "null", 4);
}

bool json_string(const char *text, const char *path, char *buf, unsigned size)
{
	const char *p = find(text, path);
	if (!p || *p != '"' || size == 0)
		return false;
	unsigned n = 0;
	for (p++; *p && *p != '"'; p++) {
		if (*p == '\\' && (p[1] == '"' || p[1] == '\\'))
			p++;
		if (n + 1 < size)
			buf[n++] = *p;
	}
	buf[n] = '\0';
	return *p == '"';
}
