/*
 * rt_group.c - group name or number to id (see rt_group.h).
 */
#include <errno.h>
#include <grp.h>
#include <stdio.h>
#include <stdlib.h>

#include "rtloop/rt_group.h"

int rt_group_lookup(const char *name, gid_t *gid)
{
	char *end;
	errno = 0;
	unsigned long n = strtoul(name, &end, 10);
	if (*name && !*end && errno == 0 && n < (gid_t)-1) {
		*gid = (gid_t)n;
		return 0;
	}
	struct group gr, *res = NULL;
	char buf[4096];
	if (getgrnam_r(name, &gr, buf, sizeof buf, &res) != 0 || !res)
		return -1;
	*gid = res->gr_gid;
	return 0;
}

int rt_group_of_key(const char *file, const char *key, const char *name, gid_t *gid,
		    char *err, size_t errlen)
{
	*gid = (gid_t)-1;
	if (!name[0] || rt_group_lookup(name, gid) == 0)
		return 0;
	snprintf(err, errlen,
		 "%s: %s: no group \"%s\" on this system: create it (groupadd %s) or change the key",
		 file, key, name, name);
	return -1;
}
