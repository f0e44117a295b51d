/*
 * sock_auth.h - who may use the control socket: the peer's credentials as
 * the kernel recorded them at connect time (SO_PEERCRED for uid, gid and
 * pid; SO_PEERGROUPS for the supplementary groups), authorised when the
 * peer is root or has the configured group as its primary or a
 * supplementary group.
 *
 * Invariants
 *  - Credentials come from the kernel, never from the peer's words.
 *  - Supplementary groups are the peer process's own at connect time
 *    (SO_PEERGROUPS, Linux >= 4.13), not /etc/group's idea of its user;
 *    kernels without it fall back to /proc/<pid>/status (the process's
 *    groups now).
 *  - Any failure to learn the credentials refuses the peer.
 */
#ifndef RTRIG_RTLOOP_SOCK_AUTH_H
#define RTRIG_RTLOOP_SOCK_AUTH_H

#include <stdbool.h>
#include <stddef.h>
#include <sys/types.h>

struct sock_peer {
	pid_t pid;
	uid_t uid;
	gid_t gid;
};

/* Pure: the rule. group (gid_t)-1 means "root only". */
bool sock_authorised(uid_t uid, gid_t gid, const gid_t *groups, size_t ngroups, gid_t group);

/*
 * The peer of connected socket fd: 1 authorised, 0 refused, -1 when its
 * credentials could not be read; *peer filled when known; why (for 0 and -1)
 * is a sentence for the peer and the log.
 */
int sock_peer_check(int fd, gid_t group, const char *group_name, struct sock_peer *peer,
		    char *why, size_t whylen);

#endif
