/*
 * bench_busrun.c - the bus side of `make bench-bus`: the writer and reader
 * processes of the latency and throughput runs (see bench_bus.c for what is
 * measured). Invariants: every record a reader takes is checked (sequence
 * and payload) and received + lost must equal what the writer published,
 * else bench_problems counts it; every channel is unlinked after its run.
 */
#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/bench/bench_busrun.h"

char bench_instance[32];
int bench_problems;


struct bus_arg {
	struct bench_ctl *c;
	const char *channel;
	int nreaders;
	int index; /* which reader */
	uint64_t n;
	int64_t period_ns; /* latency: pacing */
	int64_t *lat;      /* latency samples (reader 0), NULL for throughput */
};

const char *const bench_reader_role[BENCH_MAX_READERS] = { "bus reader 1", "bus reader 2",
								 "bus reader 3" };

static struct bus_writer *open_writer(const struct bus_arg *a)
{
	struct bus_writer *w = bus_writer_open(bench_instance, a->channel, BENCH_REC_TYPE,
					       sizeof(struct bench_rec), NULL);
	if (!w)
		bench_child_fail("bus writer: %s", bus_errmsg());
	return w;
}

/* Attaches as soon as the writer has created the channel. */
static struct bus_reader *open_reader(const struct bus_arg *a, const char *role)
{
	for (;;) {
		struct bus_reader *r = bus_reader_open(bench_instance, a->channel, BENCH_REC_TYPE,
						       sizeof(struct bench_rec), BUS_FROM_HEAD);
		if (r)
			return r;
		if (errno != ENOENT && errno != EAGAIN)
			bench_child_fail("%s: %s", role, bus_errmsg());
		bench_check_deadline(a->c, role, "waiting for the writer to create the channel");
		bench_sleep_ns(1000000);
	}
}

/* received + lost must be exactly how far the cursor moved. */
static void check_accounting(const struct bus_reader *r, uint64_t start, uint64_t count,
			     const char *role)
{
	uint64_t moved = bus_reader_cursor(r) - start;
	if (moved != count)
		bench_child_fail("%s: bus accounting is off: received + lost = %llu but the "
				 "cursor moved %llu (a bug in bus_reader_next's lost count)",
				 role, (unsigned long long)count, (unsigned long long)moved);
}

static int lat_writer(void *p)
{
	const struct bus_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = "bus writer";
	bench_child_sched(BENCH_CPU_WRITER, 1, &c->writer, role);
	struct bus_writer *w = open_writer(a);
	bench_wait_word(c, &c->ready, 1, role, "waiting for the reader to attach");
	struct bench_rec rec;
	memset(&rec, 0, sizeof rec);
	int64_t next = 0;
	for (uint64_t i = 0; i < a->n; i++) {
		bench_rec_fill(&rec, bus_writer_head(w));
		int64_t now;
		while ((now = bus_now_ns()) < next)
			bench_relax();
		rec.h.t_ns = now;
		bus_writer_publish(w, &rec, now);
		next = now + a->period_ns;
	}
	c->writer.received = a->n;
	bus_writer_close(w);
	return 0;
}

static int tp_writer(void *p)
{
	const struct bus_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = "bus writer";
	bench_child_sched(BENCH_CPU_WRITER, 1, &c->writer, role);
	struct bus_writer *w = open_writer(a);
	bench_wait_word(c, &c->ready, (uint32_t)a->nreaders, role,
			"waiting for the readers to attach");
	struct bench_rec rec;
	memset(&rec, 0, sizeof rec);
	const uint64_t first = bus_writer_head(w);
	const int64_t t0 = bus_now_ns();
	for (uint64_t i = 0; i < a->n; i++) {
		bench_rec_fill(&rec, first + i);
		/* A distinct, increasing stamp per record; the heartbeat store
		 * is part of every publish, without timing a clock read per
		 * record (a real writer has its cycle's "now" at hand). */
		rec.h.t_ns = t0 + (int64_t)i;
		bus_writer_publish(w, &rec, rec.h.t_ns);
	}
	c->writer.t_end_ns = bus_now_ns();
	c->writer.t_start_ns = t0;
	c->writer.received = a->n;
	bus_writer_close(w);
	return 0;
}

/* Both runs' reader: checks every record and the accounting; in the latency
 * run (a->lat set) also takes now - t_ns of each record it receives. */
static int reader(void *p)
{
	const struct bus_arg *a = p;
	struct bench_ctl *c = a->c;
	const char *role = bench_reader_role[a->index];
	struct bench_party *me = &c->reader[a->index];
	/* Several readers share CPU 1. Under SCHED_FIFO alone the first would
	 * run to the end before the others start, and under SCHED_OTHER any
	 * other load on CPU 1 would take their place; so they run SCHED_FIFO
	 * and each yields to the next whenever it has caught up. */
	const int share = a->nreaders > 1;
	bench_child_sched(BENCH_CPU_READER, 1, me, role);
	struct bus_reader *r = open_reader(a, role);
	const uint64_t start = bus_reader_cursor(r);
	/* release: pairs with the writer's acquire in bench_wait_word(). */
	atomic_fetch_add_explicit(&c->ready, 1, memory_order_release);
	struct bench_rec rec;
	uint64_t count = 0, received = 0, lost_total = 0, bad = 0;
	uint32_t idle = 0;
	while (count < a->n) {
		uint64_t lost = 0;
		int got = bus_reader_next(r, &rec, &lost);
		int64_t now = got && a->lat ? bus_now_ns() : 0;
		count += lost;
		lost_total += lost;
		if (got) {
			if (count >= a->n)
				bench_child_fail("%s: the bus delivered more records than the "
						 "writer published (%llu)",
						 role, (unsigned long long)a->n);
			if (a->lat)
				a->lat[received] = now - rec.h.t_ns;
			if (!bench_rec_ok(&rec, start + count))
				bad++;
			count++;
			received++;
		} else {
			if (!share)
				bench_relax();
			else if (sched_yield() < 0)
				bench_child_fail("%s: sched_yield: %s", role, strerror(errno));
			if ((++idle & 0xffffu) == 0) {
				bench_check_deadline(c, role, "waiting for a record");
				check_accounting(r, start, count, role);
			}
		}
	}
	me->t_end_ns = bus_now_ns();
	check_accounting(r, start, count, role);
	if (count != a->n)
		bench_child_fail("%s: received %llu + lost %llu records, the writer published "
				 "%llu",
				 role, (unsigned long long)received,
				 (unsigned long long)lost_total, (unsigned long long)a->n);
	me->received = received;
	me->lost = lost_total;
	me->bad = bad;
	bus_reader_close(r);
	return 0;
}

/* Removes a run's channel; on the failure path it may not exist. */
static void unlink_channel(const char *channel, int must_exist)
{
	if (bus_unlink(bench_instance, channel) < 0 && (must_exist || errno != ENOENT)) {
		bench_error("%s", bus_errmsg());
		bench_problems++;
	}
}

int bench_bus_latency(struct bench_ctl *c, int64_t *samples, size_t n, struct bench_lat *out)
{
	struct bus_arg a = { .c = c,
			     .channel = "lat",
			     .nreaders = 1,
			     .n = n,
			     .period_ns = LAT_PERIOD_NS,
			     .lat = samples };
	const struct bench_role roles[] = {
		{ "bus writer", lat_writer, &a, &c->writer, 1 },
		{ bench_reader_role[0], reader, &a, &c->reader[0], 1 },
	};
	int rc = bench_run(c, 30000000000LL, roles, 2);
	unlink_channel(a.channel, rc == 0);
	if (rc != 0)
		return rc;
	const struct bench_party *r = &c->reader[0];
	*out = (struct bench_lat){ .received = r->received, .lost = r->lost, .bad = r->bad };
	bench_pct_compute(samples, (size_t)r->received, &out->pct);
	return 0;
}

int bench_bus_throughput(struct bench_ctl *c, int nreaders, struct bench_tp *out)
{
	static const char *const chan[] = { "tp0", "tp1", "tp2", "tp3" };
	struct bus_arg a[1 + BENCH_MAX_READERS];
	struct bench_role roles[1 + BENCH_MAX_READERS];
	for (int j = 0; j <= nreaders; j++) {
		a[j] = (struct bus_arg){ .c = c,
					 .channel = chan[nreaders],
					 .nreaders = nreaders,
					 .index = j - 1,
					 .n = TP_RECORDS };
		if (j == 0)
			roles[j] = (struct bench_role){ "bus writer", tp_writer, &a[j], &c->writer,
							1 };
		else
			roles[j] = (struct bench_role){ bench_reader_role[j - 1], reader, &a[j],
							&c->reader[j - 1], 1 };
	}
	int rc = bench_run(c, 10000000000LL, roles, 1 + nreaders);
	unlink_channel(chan[nreaders], rc == 0);
	if (rc != 0)
		return rc;
	bench_tp_from_ctl(c, nreaders, TP_RECORDS, out);
	return 0;
}

