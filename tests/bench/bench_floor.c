/*
 * bench_floor.c - the hardware floor of `make bench-bus`: two processes, the
 * pinger on CPU 0 and the answerer on CPU 1, bounce one shared cache line.
 * The pinger stores 2i+1 and spins until it reads 2i+2; the answerer spins
 * for 2i+1 and stores 2i+2. One-way latency = round trip / 2: the least any
 * shared-memory transport between these two cores can cost.
 * Also the noise probe: how often, and for how long, a pinned SCHED_FIFO
 * spinner loses its CPU on this machine.
 *
 * Invariants
 *  - The line (bench_ctl.pingpong) holds nothing else, and exactly one side
 *    is waiting for it at any time: round i is over when the pinger reads
 *    2i+2, and no round starts before the previous one is over.
 *  - Waits poll with one pause per failed poll, like every consumer in this
 *    benchmark, and are bounded by the run's deadline.
 *  - Callers size a run to spin well under BENCH_BUSY_NS (see bench_util.h).
 */
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

#include "tests/bench/bench_util.h"

struct floor_arg {
	struct bench_ctl *c;
	int64_t *rtt;
	size_t n;
};

static int pinger(void *p)
{
	const struct floor_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = "floor pinger";
	bench_child_sched(BENCH_CPU_WRITER, 1, &c->writer, role);
	bench_wait_word(c, &c->ready, 1, role, "waiting for the answerer");
	for (size_t i = 0; i < a->n; i++) {
		const uint64_t ping = 2 * (uint64_t)i + 1, pong = ping + 1;
		int64_t t0 = bus_now_ns();
		/* relaxed: the value is the whole message, no other data travels
		 * with it, so there is nothing to order; the answerer's relaxed
		 * load below is its counterpart. */
		atomic_store_explicit(&c->pingpong, ping, memory_order_relaxed);
		uint32_t spins = 0;
		/* relaxed: counterpart of the answerer's relaxed store of pong. */
		while (atomic_load_explicit(&c->pingpong, memory_order_relaxed) != pong) {
			bench_relax();
			if ((++spins & 0xffffu) == 0)
				bench_check_deadline(c, role, "waiting for an answer");
		}
		a->rtt[i] = bus_now_ns() - t0;
	}
	c->writer.received = a->n;
	return 0;
}

static int answerer(void *p)
{
	const struct floor_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = "floor answerer";
	bench_child_sched(BENCH_CPU_READER, 1, &c->reader[0], role);
	/* release: pairs with the pinger's acquire in bench_wait_word(). */
	atomic_store_explicit(&c->ready, 1, memory_order_release);
	for (size_t i = 0; i < a->n; i++) {
		const uint64_t ping = 2 * (uint64_t)i + 1;
		uint32_t spins = 0;
		/* relaxed: counterpart of the pinger's relaxed store of ping. */
		while (atomic_load_explicit(&c->pingpong, memory_order_relaxed) != ping) {
			bench_relax();
			if ((++spins & 0xffffu) == 0)
				bench_check_deadline(c, role, "waiting for a ping");
		}
		/* relaxed: the pinger's relaxed load is its counterpart. */
		atomic_store_explicit(&c->pingpong, ping + 1, memory_order_relaxed);
	}
	c->reader[0].received = a->n;
	return 0;
}

struct noise_arg {
	struct bench_ctl *c;
	int cpu;
	int64_t duration_ns;
};

static int noise_spinner(void *p)
{
	const struct noise_arg *a = p;
	struct bench_party *me = a->cpu == BENCH_CPU_WRITER ? &a->c->writer : &a->c->reader[0];
	bench_child_sched(a->cpu, 1, me, "noise probe");
	uint64_t stalls = 0;
	int64_t stalled = 0, max = 0;
	const int64_t t0 = bus_now_ns();
	int64_t last = t0;
	while (last - t0 < a->duration_ns) {
		int64_t t = bus_now_ns(), gap = t - last;
		if (gap > BENCH_STALL_NS) {
			stalls++;
			stalled += gap;
		}
		if (gap > max)
			max = gap;
		last = t;
	}
	me->t_start_ns = t0;
	me->t_end_ns = last;
	me->stalls = stalls;
	me->stalled_ns = stalled;
	me->max_stall_ns = max;
	return 0;
}

int bench_noise_run(struct bench_ctl *c, int64_t duration_ns)
{
	struct noise_arg a0 = { c, BENCH_CPU_WRITER, duration_ns };
	struct noise_arg a1 = { c, BENCH_CPU_READER, duration_ns };
	const struct bench_role roles[] = {
		{ "noise probe on CPU 0", noise_spinner, &a0, &c->writer, 1 },
		{ "noise probe on CPU 1", noise_spinner, &a1, &c->reader[0], 1 },
	};
	return bench_run(c, duration_ns + 5000000000LL, roles, 2);
}

int bench_floor_run(struct bench_ctl *c, int64_t *samples, size_t n, struct bench_pct *out)
{
	struct floor_arg a = { .c = c, .rtt = samples, .n = n };
	const struct bench_role roles[] = {
		{ "floor pinger", pinger, &a, &c->writer, 1 },
		{ "floor answerer", answerer, &a, &c->reader[0], 1 },
	};
	int rc = bench_run(c, 20000000000LL, roles, 2);
	if (rc != 0)
		return rc;
	bench_pct_compute(samples, n, out);
	bench_pct_scale(out, 2);
	return 0;
}
