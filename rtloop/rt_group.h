/*
 * rt_group.h - group names of the rig's files (bus.group, the control
 * socket's group) resolved to ids, for every daemon. Not real-time: it may
 * read /etc/group or ask NSS.
 */
#ifndef RTRIG_RTLOOP_RT_GROUP_H
#define RTRIG_RTLOOP_RT_GROUP_H

#include <sys/types.h>

/* Resolves a group name or number into *gid: 0, or -1 when there is no
 * such group. */
int rt_group_lookup(const char *name, gid_t *gid);

#endif
