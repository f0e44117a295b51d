/*
 * canhub_main.c - `canhub PATH`: the emulator's CAN hub on its own, for
 * development and tests (rigsim runs the same hub inside). Runs until
 * SIGINT or SIGTERM, then removes its socket and prints what it relayed.
 * Exit status 0; 2 for a bad command line (a path that is empty, too long
 * for a Unix socket or not printable ASCII, an unknown option); 1 when it
 * cannot listen (a missing directory, another hub serving the path: its
 * PATH.lock is held) or serving fails.
 */
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/un.h>

#include "drivers/can/can_hub.h"

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
	(void)sig;
	stop = 1;
}

static void usage(FILE *f)
{
	fprintf(f, "usage: canhub PATH\n  relays CAN frames between the clients of the Unix "
		   "socket PATH\n  (drivers reach it with interface = hub:PATH)\n");
}

/* NULL when path can name the hub's socket, else why not. The path is
 * printed in logs and written into config files as hub:PATH, so it is
 * plain printable ASCII. */
static const char *path_problem(const char *path)
{
	struct sockaddr_un a;
	if (!*path)
		return "the socket path is empty";
	if (*path == '-')
		return "unknown option (the only one is --help)";
	if (strlen(path) >= sizeof a.sun_path)
		return "the socket path is too long for a Unix socket (at most 107 bytes)";
	for (const char *c = path; *c; c++)
		if (*c < 0x20 || *c > 0x7e)
			return "the socket path has a byte that is not printable ASCII";
	return NULL;
}

int main(int argc, char **argv)
{
	if (argc == 2 && !strcmp(argv[1], "--help")) {
		usage(stdout);
		return 0;
	}
	if (argc != 2) {
		fprintf(stderr, "canhub: %s\n", argc < 2 ? "no socket path given" : "too many arguments");
		usage(stderr);
		return 2;
	}
	const char *why = path_problem(argv[1]);
	if (why) {
		fprintf(stderr, "canhub: %s; give a path such as /run/rtrig/can.sock\n", why);
		return 2;
	}
	struct sigaction sa = { .sa_handler = on_signal };
	if (sigaction(SIGINT, &sa, NULL) < 0 || sigaction(SIGTERM, &sa, NULL) < 0) {
		perror("canhub: sigaction");
		return 1;
	}
	static struct can_hub h;
	char err[CAN_PORT_ERR_MAX];
	if (can_hub_open(&h, argv[1], err) < 0) {
		fprintf(stderr, "canhub: %s\n", err);
		return 1;
	}
	while (!stop) {
		int rc = can_hub_run(&h, 200);
		if (rc < 0) {
			fprintf(stderr, "canhub: %s: %s\n", argv[1], strerror(-rc));
			can_hub_close(&h);
			return 1;
		}
	}
	fprintf(stderr,
		"canhub: %llu frames relayed, %llu dropped, %llu interface errors never "
		"delivered (a client that did not read)\n",
		(unsigned long long)h.frames, (unsigned long long)h.dropped_total,
		(unsigned long long)h.notes_lost);
	can_hub_close(&h);
	return 0;
}
