/*
 * rt_group.h - group names of the rig's files (bus.group, the control
 * socket's group) resolved to ids, for every daemon. Not real-time: it may
 * read /etc/group or ask NSS.
 */
#ifndef RTRIG_RTLOOP_RT_GROUP_H
#define RTRIG_RTLOOP_RT_GROUP_H

#include <stddef.h>
#include <sys/types.h>

/* Resolves a group name or number into *gid: 0, or -1 when there is no
 * such group. */
int rt_group_lookup(const char *name, gid_t *gid);

/*
 * The group of configuration key `key` (e.g. "bus.group") of file `file`:
 * "" gives (gid_t)-1 (leave as created). 0, or -1 with err set to
 * "file: key: no group \"name\" on this system: create it (groupadd name)
 * or change the key".
 */
int rt_group_of_key(const char *file, const char *key, const char *name, gid_t *gid,
		    char *err, size_t errlen);

#endif
