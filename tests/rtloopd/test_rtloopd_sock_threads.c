/*
 * test_rtloopd_sock_threads.c - the control socket's hand-over to the
 * control cycle in one process, two threads, as rtloop runs them (also
 * under ThreadSanitizer, `make tsan`):
 *  - the non-real-time side: the socket server (sock_server) with rtloop's
 *    request handling (rtl_cmds: limits, mailbox, verdicts) serving
 *    several clients of this process that each send a stream of requests
 *    (set points, live parameters, modes, get) and read their replies;
 *  - the real-time side: a thread stepping a real controller at a fast
 *    period on the requests it takes from the mailbox (as rtl_core_step),
 *    writing the verdicts back.
 * Checked: every request gets exactly one reply, in order, "ok" for the
 * valid ones and the limit's refusal for the out-of-range ones; at the
 * end the parameter mirror of the socket side equals the controller's own
 * parameters (`get` prints the same) and holds the last value sent.
 */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "rtloop/ctl_controller.h"
#include "rtloop/rtloop_cmds.h"
#include "rtloop/rtloop_mbox.h"
#include "rtloop/rtloop_report.h"
#include "rtloop/sock_server.h"
#include "tests/testutil.h"
#include "tools/rigsim/offline.h"

#define CLIENTS 4
#define REQUESTS 300 /* per client */

static struct offline_config cfg;
static struct cfg_schema schemas[OFFLINE_NSCHEMAS];
static struct rtl_mbox mbox;
static struct rtl_cmds cmds;
static struct sock_server srv;
static struct ctl_controller *ctl;
static atomic_bool rt_stop;
static atomic_ulong rt_taken;
static double last_kp; /* the last wob_kp handed to rtl_cmds (all are accepted) */

static int64_t now_ns(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* The control cycle: take, step, give the verdicts back (rtl_core_step's
 * request half), every 100 us. */
static void *rt_main(void *arg)
{
	(void)arg;
	struct ctl_inputs in;
	memset(&in, 0, sizeof in);
	for (int ch = 0; ch < CTL_CHAN_COUNT; ch++)
		in.chan[ch] = CTL_FRESH;
	struct ctl_request req[RTL_MBOX_SLOTS];
	uint32_t idx[RTL_MBOX_SLOTS];
	struct ctl_outputs out;
	int64_t period_ns = llround(cfg.ctl.control.period_s * 1e9);
	while (!atomic_load(&rt_stop)) {
		size_t n = rtl_mbox_take(&mbox, req, idx, RTL_MBOX_SLOTS);
		in.t_ns += period_ns;
		in.requests = req;
		in.n_requests = n;
		ctl_controller_step(ctl, &in, &out);
		if (n) {
			rtl_mbox_finish(&mbox, req, idx, n);
			atomic_fetch_add(&rt_taken, n);
		}
		struct timespec d = { 0, 100000 };
		while (clock_nanosleep(CLOCK_MONOTONIC, 0, &d, &d) == EINTR)
			;
	}
	return NULL;
}

static int on_line(void *arg, struct sock_client *c, const char *line, size_t len)
{
	(void)arg;
	static char reply[RTL_REPLY_MAX];
	static const char kp[] = "set control.wob_kp_m_s_per_n=";
	if (len > sizeof kp && !strncmp(line, kp, sizeof kp - 1))
		last_kp = strtod(line + sizeof kp - 1, NULL);
	if (rtl_cmds_line(&cmds, (int)(c - srv.c), line, len, now_ns(), reply) == 1)
		return 1;
	sock_client_reply(&srv, c, reply);
	return 0;
}

static void answer(void *arg, int client, const char *reply)
{
	(void)arg;
	sock_client_reply(&srv, &srv.c[client], reply);
}

/* What client k sends as its i-th request, and the reply's start. */
static void request(int k, int i, char *line, size_t n, const char **want)
{
	*want = "ok";
	switch (i % 6) {
	case 0:
		snprintf(line, n, "set wob_n=%d\n", 5 + (k * 7 + i) % 95);
		break;
	case 1:
		snprintf(line, n, "set control.wob_kp_m_s_per_n=%d.5e-06\n", 1 + (k + i) % 9);
		break;
	case 2:
		snprintf(line, n, "set top_rpm=%d\n", 10 + (k + i) % 50);
		break;
	case 3:
		snprintf(line, n, "set wob_n=1000\n");
		*want = "error wob_n=1000: out of range";
		break;
	case 4:
		snprintf(line, n, "get control.wob_max_n\n");
		*want = "ok control.wob_max_n=100";
		break;
	default:
		snprintf(line, n, "%s\n", (i / 6) % 2 ? "mode open-loop" : "mode idle");
		break;
	}
}

struct client {
	int fd;
	int sent, got;
	char in[RTL_REPLY_MAX + 2];
	size_t nin;
};

/* Reads what arrived; checks each complete reply against its request. */
static void client_read(struct client *c, int k)
{
	for (;;) {
		ssize_t r = read(c->fd, c->in + c->nin, sizeof c->in - 1 - c->nin);
		if (r < 0 && (errno == EAGAIN || errno == EINTR))
			return;
		assert_true(r > 0);
		c->nin += (size_t)r;
		char *nl;
		while ((nl = memchr(c->in, '\n', c->nin))) {
			*nl = '\0';
			char line[128];
			const char *want;
			request(k, c->got, line, sizeof line, &want);
			if (strncmp(c->in, want, strlen(want)))
				print_error("client %d request %d \"%.*s\": \"%s\" (expected \"%s...\")\n",
					    k, c->got, (int)strlen(line) - 1, line, c->in, want);
			assert_true(!strncmp(c->in, want, strlen(want)));
			c->got++;
			size_t used = (size_t)(nl - c->in) + 1;
			memmove(c->in, nl + 1, c->nin - used);
			c->nin -= used;
		}
	}
}

static void test_requests_cross_to_the_cycle(void **state)
{
	(void)state;
	char err[CFG_ERR_MAX];
	assert_int_equal(offline_config_load(&cfg, "config/sim.ini", NULL, 0, err), 0);
	size_t ns = offline_schemas(&cfg, schemas);
	const char *why = NULL;
	ctl = ctl_controller_new(&cfg.ctl, &why);
	assert_non_null(ctl);
	rtl_mbox_init(&mbox);
	rtl_cmds_init(&cmds, &mbox, &cfg.ctl, schemas, ns, NULL, NULL, 30.0);
	char path[108], serr[SOCK_ERR_MAX];
	snprintf(path, sizeof path, "/tmp/%s.sock", tu_instance("sockthr"));
	if (sock_server_open(&srv, path, 0600, getegid(), "ours", on_line, NULL, serr) < 0)
		fail_msg("%s", serr);

	pthread_t rt;
	atomic_store(&rt_stop, false);
	assert_int_equal(pthread_create(&rt, NULL, rt_main, NULL), 0);

	struct client cl[CLIENTS];
	for (int k = 0; k < CLIENTS; k++) {
		memset(&cl[k], 0, sizeof cl[k]);
		cl[k].fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
		assert_true(cl[k].fd >= 0);
		struct sockaddr_un a = { .sun_family = AF_UNIX };
		snprintf(a.sun_path, sizeof a.sun_path, "%s", path);
		/* a Unix stream connect completes at once (the backlog holds it) */
		assert_int_equal(connect(cl[k].fd, (struct sockaddr *)&a, sizeof a), 0);
	}
	int64_t deadline = now_ns() + 120 * INT64_C(1000000000);
	int done = 0;
	while (done < CLIENTS) {
		assert_true(now_ns() < deadline);
		/* each client keeps a few requests in flight (the server queues them) */
		for (int k = 0; k < CLIENTS; k++) {
			struct client *c = &cl[k];
			while (c->sent < REQUESTS && c->sent - c->got < 3) {
				char line[128];
				const char *want;
				request(k, c->sent, line, sizeof line, &want);
				ssize_t w = send(c->fd, line, strlen(line), MSG_NOSIGNAL);
				if (w < 0 && errno == EAGAIN)
					break;
				assert_int_equal(w, (ssize_t)strlen(line));
				c->sent++;
			}
		}
		struct pollfd pfd[1 + SOCK_MAX_CLIENTS + CLIENTS];
		size_t n = sock_server_pollfds(&srv, pfd);
		for (int k = 0; k < CLIENTS; k++)
			pfd[n + (size_t)k] = (struct pollfd){ .fd = cl[k].fd, .events = POLLIN };
		int rc = poll(pfd, n + CLIENTS, rtl_cmds_busy(&cmds) ? 1 : 10);
		assert_true(rc >= 0 || errno == EINTR);
		sock_server_service(&srv, pfd, n);
		rtl_cmds_poll(&cmds, now_ns(), answer, NULL);
		done = 0;
		for (int k = 0; k < CLIENTS; k++) {
			if (pfd[n + (size_t)k].revents & (POLLIN | POLLHUP | POLLERR))
				client_read(&cl[k], k);
			done += cl[k].got == REQUESTS;
		}
	}
	atomic_store(&rt_stop, true);
	assert_int_equal(pthread_join(rt, NULL), 0);
	print_message("%d requests answered, %lu taken by the cycle\n", CLIENTS * REQUESTS,
		      (unsigned long)atomic_load(&rt_taken));
	assert_false(rtl_cmds_busy(&cmds));

	/* the mirror is the controller's own set, and holds the last value sent */
	static char a[RTL_REPLY_MAX], b[RTL_REPLY_MAX];
	rtl_report_get(&cmds.live, "", a, sizeof a);
	rtl_report_get(ctl_controller_params(ctl), "", b, sizeof b);
	assert_string_equal(a, b);
	assert_true(last_kp > 0 && cmds.live.control.wob_kp_m_s_per_n == last_kp);
	for (int k = 0; k < CLIENTS; k++)
		close(cl[k].fd);
	sock_server_close(&srv);
	ctl_controller_free(ctl);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_requests_cross_to_the_cycle),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
