/*
 * bench_ckring.c - the baseline of `make bench-bus`: Concurrency Kit's SPSC
 * ring (ck_ring, <ck_ring.h>) carrying the same 56-byte record between two
 * processes, the producer on CPU 0 and the consumer on CPU 1, through a
 * MAP_SHARED anonymous mapping that both inherit at the same address.
 *
 * Invariants
 *  - One producer and one consumer per ring, as ck_ring's SPSC contract
 *    requires. The ring keeps only offsets (no pointers), and the mapping
 *    is at the same address in both processes anyway.
 *  - The ring is initialised by the parent before either child exists.
 *  - Every record is delivered: the producer spins (one pause per attempt)
 *    while the ring is full, the consumer spins while it is empty, both
 *    bounded by the run's deadline. The consumer checks every record's
 *    sequence and payload (bad), so the timing is of correct transfers.
 *  - Same pacing and timing as the bus runs in bench_bus.c, so the two are
 *    comparable line for line.
 *
 * Memory ordering is ck_ring's own: the producer's ck_pr_fence_store()
 * before publishing p_tail pairs with the consumer's ck_pr_fence_load()
 * after reading it, and the consumer's fence before c_head pairs with the
 * producer's load of c_head. This file adds none.
 */
#include <stdalign.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <ck_ring.h>

#include "tests/bench/bench_util.h"

struct ck_area {
	alignas(64) struct ck_ring ring;
	alignas(64) struct bench_rec buf[BENCH_RING_SLOTS];
};

/* Typed SPSC enqueue/dequeue that copy struct bench_rec by value. */
CK_RING_PROTOTYPE(bench, bench_rec)

struct ck_arg {
	struct bench_ctl *c;
	struct ck_area *area;
	int64_t *lat; /* latency samples, or NULL for throughput */
	uint64_t n;
	int64_t period_ns;
};

/* Enqueues *rec, spinning while the ring is full. */
static void enqueue(struct bench_ctl *c, struct ck_area *a, struct bench_rec *rec,
		    const char *role)
{
	uint32_t spins = 0;
	while (!ck_ring_enqueue_spsc_bench(&a->ring, a->buf, rec)) {
		bench_relax();
		if ((++spins & 0xffffu) == 0)
			bench_check_deadline(c, role, "waiting for room in the ring");
	}
}

static int lat_producer(void *p)
{
	const struct ck_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = "ck_ring producer";
	bench_child_sched(BENCH_CPU_WRITER, 1, &c->writer, role);
	bench_wait_word(c, &c->ready, 1, role, "waiting for the consumer");
	struct bench_rec rec;
	memset(&rec, 0, sizeof rec);
	int64_t next = 0;
	for (uint64_t i = 0; i < a->n; i++) {
		bench_rec_fill(&rec, i);
		int64_t now;
		while ((now = bus_now_ns()) < next)
			bench_relax();
		rec.h.t_ns = now;
		enqueue(c, a->area, &rec, role);
		next = now + a->period_ns;
	}
	c->writer.received = a->n;
	return 0;
}

static int tp_producer(void *p)
{
	const struct ck_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = "ck_ring producer";
	bench_child_sched(BENCH_CPU_WRITER, 1, &c->writer, role);
	bench_wait_word(c, &c->ready, 1, role, "waiting for the consumer");
	struct bench_rec rec;
	memset(&rec, 0, sizeof rec);
	const int64_t t0 = bus_now_ns();
	for (uint64_t i = 0; i < a->n; i++) {
		bench_rec_fill(&rec, i);
		/* A distinct, increasing stamp per record without timing a clock
		 * read per record (same as the bus writer). */
		rec.h.t_ns = t0 + (int64_t)i;
		enqueue(c, a->area, &rec, role);
	}
	c->writer.t_end_ns = bus_now_ns();
	c->writer.t_start_ns = t0;
	c->writer.received = a->n;
	return 0;
}

/* Both runs' consumer: checks every record; in the latency run (a->lat set)
 * also takes now - t_ns of each. */
static int consumer(void *p)
{
	const struct ck_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = "ck_ring consumer";
	bench_child_sched(BENCH_CPU_READER, 1, &c->reader[0], role);
	/* release: pairs with the producer's acquire in bench_wait_word(). */
	atomic_store_explicit(&c->ready, 1, memory_order_release);
	struct bench_rec rec;
	uint64_t got = 0, bad = 0;
	uint32_t spins = 0;
	while (got < a->n) {
		if (!ck_ring_dequeue_spsc_bench(&a->area->ring, a->area->buf, &rec)) {
			bench_relax();
			if ((++spins & 0xffffu) == 0)
				bench_check_deadline(c, role, "waiting for a record");
			continue;
		}
		if (a->lat)
			a->lat[got] = bus_now_ns() - rec.h.t_ns;
		if (!bench_rec_ok(&rec, got))
			bad++;
		got++;
	}
	c->reader[0].t_end_ns = bus_now_ns();
	c->reader[0].received = got;
	c->reader[0].bad = bad;
	return 0;
}

static struct ck_area *area_new(void)
{
	struct ck_area *a = bench_shared_map(sizeof *a, "ck_ring");
	if (a)
		ck_ring_init(&a->ring, BENCH_RING_SLOTS);
	return a;
}

int bench_ck_latency(struct bench_ctl *c, int64_t *samples, size_t n, int64_t period_ns,
		     struct bench_lat *out)
{
	struct ck_area *area = area_new();
	if (!area)
		return -1;
	struct ck_arg a = { .c = c,
			    .area = area,
			    .lat = samples,
			    .n = n,
			    .period_ns = period_ns };
	const struct bench_role roles[] = {
		{ "ck_ring producer", lat_producer, &a, &c->writer, 1 },
		{ "ck_ring consumer", consumer, &a, &c->reader[0], 1 },
	};
	int rc = bench_run(c, 30000000000LL, roles, 2);
	bench_shared_unmap(area, sizeof *area);
	if (rc != 0)
		return rc;
	*out = (struct bench_lat){ .received = c->reader[0].received, .bad = c->reader[0].bad };
	bench_pct_compute(samples, (size_t)out->received, &out->pct);
	return 0;
}

int bench_ck_throughput(struct bench_ctl *c, uint64_t n, struct bench_tp *out)
{
	struct ck_area *area = area_new();
	if (!area)
		return -1;
	struct ck_arg a = { .c = c, .area = area, .n = n };
	const struct bench_role roles[] = {
		{ "ck_ring producer", tp_producer, &a, &c->writer, 1 },
		{ "ck_ring consumer", consumer, &a, &c->reader[0], 1 },
	};
	int rc = bench_run(c, 10000000000LL, roles, 2);
	bench_shared_unmap(area, sizeof *area);
	if (rc != 0)
		return rc;
	bench_tp_from_ctl(c, 1, n, out);
	return 0;
}
