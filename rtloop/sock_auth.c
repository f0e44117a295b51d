/*
 * sock_auth.c - control-socket peer credentials and the authorisation rule
 * (see sock_auth.h).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "rtloop/sock_auth.h"

#ifndef SO_PEERGROUPS
#define SO_PEERGROUPS 59
#endif

#define MAX_GROUPS 1024

bool sock_authorised(uid_t uid, gid_t gid, const gid_t *groups, size_t ngroups, gid_t group)
{
	if (uid == 0)
		return true;
	if (group == (gid_t)-1)
		return false;
	if (gid == group)
		return true;
	for (size_t i = 0; i < ngroups; i++)
		if (groups[i] == group)
			return true;
	return false;
}

/* Supplementary groups from /proc/<pid>/status ("Groups: 4 24 27"). */
static int proc_groups(pid_t pid, gid_t *g, size_t max, size_t *n)
{
	char path[64];
	snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
	FILE *f = fopen(path, "r");
	if (!f)
		return -1;
	char line[4096];
	int rc = -1;
	*n = 0;
	while (fgets(line, sizeof line, f)) {
		if (strncmp(line, "Groups:", 7))
			continue;
		char *p = line + 7, *end;
		for (;;) {
			unsigned long v = strtoul(p, &end, 10);
			if (end == p || *n == max)
				break;
			g[(*n)++] = (gid_t)v;
			p = end;
		}
		rc = 0;
		break;
	}
	fclose(f);
	return rc;
}

int sock_peer_check(int fd, gid_t group, const char *group_name, struct sock_peer *peer,
		    char *why, size_t whylen)
{
	struct ucred uc;
	socklen_t len = sizeof uc;
	memset(peer, 0, sizeof *peer);
	if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &uc, &len) < 0 || len != sizeof uc) {
		snprintf(why, whylen, "cannot read the peer's credentials (SO_PEERCRED: %s)",
			 strerror(errno));
		return -1;
	}
	peer->pid = uc.pid;
	peer->uid = uc.uid;
	peer->gid = uc.gid;
	static gid_t groups[MAX_GROUPS]; /* non-RT thread only */
	size_t ngroups = 0;
	if (uc.uid != 0 && group != (gid_t)-1 && uc.gid != group) {
		socklen_t gl = sizeof groups;
		if (getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups, &gl) == 0) {
			ngroups = gl / sizeof groups[0];
		} else if (errno == ENOPROTOOPT) {
			if (proc_groups(uc.pid, groups, MAX_GROUPS, &ngroups) < 0) {
				snprintf(why, whylen, "cannot read the groups of peer pid %d: %s",
					 (int)uc.pid, strerror(errno));
				return -1;
			}
		} else {
			snprintf(why, whylen, "cannot read the peer's groups (SO_PEERGROUPS: %s)",
				 strerror(errno));
			return -1;
		}
	}
	if (sock_authorised(uc.uid, uc.gid, groups, ngroups, group))
		return 1;
	if (group == (gid_t)-1)
		snprintf(why, whylen,
			 "not authorised: uid %u is not root, and rtloop.socket_group is empty (root "
			 "only)",
			 (unsigned)uc.uid);
	else
		snprintf(why, whylen,
			 "not authorised: uid %u gid %u is neither root nor in group %s (gid %u)",
			 (unsigned)uc.uid, (unsigned)uc.gid, group_name, (unsigned)group);
	return 0;
}
