/*
 * vcan_make.c - creates and deletes a vcan interface over rtnetlink (see
 * vcan_make.h): one request per call on a NETLINK_ROUTE socket, each
 * acknowledged (NLM_F_ACK) and its error returned.
 */
#include <errno.h>
#include <linux/if.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "tests/can/vcan_make.h"

struct req {
	struct nlmsghdr nh;
	struct ifinfomsg ifi;
	char attrs[256];
};

static struct rtattr *attr_put(struct req *r, unsigned short type, const void *data, size_t len)
{
	struct rtattr *a = (struct rtattr *)((char *)r + NLMSG_ALIGN(r->nh.nlmsg_len));
	a->rta_type = type;
	a->rta_len = (unsigned short)RTA_LENGTH(len);
	if (len)
		memcpy(RTA_DATA(a), data, len);
	r->nh.nlmsg_len = NLMSG_ALIGN(r->nh.nlmsg_len) + RTA_ALIGN(a->rta_len);
	return a;
}

/* Sends r and waits for its acknowledgement: 0 or -errno. */
static int talk(struct req *r, const char *what, const char *name, char *err, size_t errlen)
{
	int fd = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
	if (fd < 0) {
		int e = errno;
		snprintf(err, errlen, "%s %s: rtnetlink socket: %s", what, name, strerror(e));
		return -e;
	}
	struct sockaddr_nl kernel = { .nl_family = AF_NETLINK };
	r->nh.nlmsg_flags |= NLM_F_REQUEST | NLM_F_ACK;
	r->nh.nlmsg_seq = 1;
	int rc = 0;
	if (sendto(fd, r, r->nh.nlmsg_len, 0, (struct sockaddr *)&kernel, sizeof kernel) < 0) {
		rc = -errno;
		snprintf(err, errlen, "%s %s: rtnetlink send: %s", what, name, strerror(-rc));
	} else {
		char buf[4096];
		ssize_t n = recv(fd, buf, sizeof buf, 0);
		const struct nlmsghdr *h = (const struct nlmsghdr *)buf;
		if (n < 0) {
			rc = -errno;
			snprintf(err, errlen, "%s %s: rtnetlink receive: %s", what, name,
				 strerror(-rc));
		} else if (!NLMSG_OK(h, (size_t)n) || h->nlmsg_type != NLMSG_ERROR) {
			rc = -EPROTO;
			snprintf(err, errlen, "%s %s: rtnetlink answered no acknowledgement", what,
				 name);
		} else {
			const struct nlmsgerr *e = NLMSG_DATA(h);
			rc = e->error; /* 0 or -errno */
			if (rc)
				snprintf(err, errlen, "%s %s: the kernel refused: %s%s", what, name,
					 strerror(-rc),
					 rc == -EOPNOTSUPP ? " (no vcan driver in this kernel)"
					 : rc == -EPERM	   ? " (needs CAP_NET_ADMIN)"
							   : "");
		}
	}
	close(fd);
	return rc;
}

static void start(struct req *r, unsigned short type, unsigned short flags, const char *name)
{
	memset(r, 0, sizeof *r);
	r->nh.nlmsg_len = NLMSG_LENGTH(sizeof r->ifi);
	r->nh.nlmsg_type = type;
	r->nh.nlmsg_flags = flags;
	r->ifi.ifi_family = AF_UNSPEC;
	attr_put(r, IFLA_IFNAME, name, strlen(name) + 1);
}

int vcan_create(const char *name, char *err, size_t errlen)
{
	if (strlen(name) >= IFNAMSIZ) {
		snprintf(err, errlen, "vcan %s: name longer than %d bytes", name, IFNAMSIZ - 1);
		return -EINVAL;
	}
	struct req r;
	start(&r, RTM_NEWLINK, NLM_F_CREATE | NLM_F_EXCL, name);
	struct rtattr *info = attr_put(&r, IFLA_LINKINFO, NULL, 0);
	attr_put(&r, IFLA_INFO_KIND, "vcan", 4);
	info->rta_len = (unsigned short)((char *)&r + r.nh.nlmsg_len - (char *)info);
	int rc = talk(&r, "creating vcan", name, err, errlen);
	if (rc)
		return rc;
	rc = vcan_set_up(name, true, err, errlen);
	if (rc) {
		char ignored[160];
		vcan_delete(name, ignored, sizeof ignored);
	}
	return rc;
}

int vcan_set_up(const char *name, bool up, char *err, size_t errlen)
{
	struct req r;
	start(&r, RTM_NEWLINK, 0, name);
	r.ifi.ifi_flags = up ? IFF_UP : 0;
	r.ifi.ifi_change = IFF_UP;
	return talk(&r, up ? "bringing up vcan" : "taking down vcan", name, err, errlen);
}

int vcan_delete(const char *name, char *err, size_t errlen)
{
	struct req r;
	start(&r, RTM_DELLINK, 0, name);
	return talk(&r, "deleting vcan", name, err, errlen);
}
