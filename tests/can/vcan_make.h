/*
 * vcan_make.h - the CAN tests' own virtual CAN interface: created through
 * rtnetlink (RTM_NEWLINK, link kind "vcan", brought up), deleted after,
 * so a test runs on real SocketCAN where the kernel has the vcan driver
 * (and CAP_NET_ADMIN), without touching an interface someone else made.
 *
 * Invariant: vcan_delete() removes only an interface vcan_create() made.
 */
#ifndef RTRIG_TESTS_CAN_VCAN_MAKE_H
#define RTRIG_TESTS_CAN_VCAN_MAKE_H

#include <stdbool.h>
#include <stddef.h>

/* Creates and brings up the vcan interface name (at most IFNAMSIZ - 1
 * bytes). 0, or -errno with why (which step the kernel refused) in err. */
int vcan_create(const char *name, char *err, size_t errlen);
/* Brings it up or takes it down. 0, or -errno with why in err. */
int vcan_set_up(const char *name, bool up, char *err, size_t errlen);
/* Deletes it. 0, or -errno with why in err. */
int vcan_delete(const char *name, char *err, size_t errlen);

#endif
