/*
 * offline_daemon.h - the start of every driver daemon's main() (xbeed,
 * servod, loadcelld): the shared command line (rtloop/rt_cli.h), the whole
 * rig configuration through the one list of sections (offline.h),
 * --dump-config, the bus instance checked against the daemon's channel
 * name, and bus.group resolved. One way for all of them, one set of
 * messages ("prog: file:line: key: problem", exit status 2).
 */
#ifndef RTRIG_RIGSIM_OFFLINE_DAEMON_H
#define RTRIG_RIGSIM_OFFLINE_DAEMON_H

#include <stdio.h>
#include <sys/types.h>

#include "tools/rigsim/offline.h"

/*
 * Parses argv and loads *cfg. Returns -1 when the daemon should run (with
 * *bus_gid the group of its segments, (gid_t)-1 for its own), or the exit
 * status to leave with: 0 after --help or --dump-config, 1 when the dump
 * could not be written, 2 on a usage or configuration error (said on
 * stderr).
 */
int offline_daemon_start(int argc, char **argv, const char *prog, void (*usage)(FILE *f),
			 const char *channel, struct offline_config *cfg, gid_t *bus_gid);

#endif
