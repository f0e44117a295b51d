/*
 * test_bus_threads.c - the ring protocol under concurrency, in one process
 * so that ThreadSanitizer (make tsan) can check it: a writer thread, three
 * `next` reader threads and one `latest` reader thread share the writer's
 * mapping (readers wrap it, so the sanitizer sees the same addresses).
 * Every record read is intact and in order; received + lost = published.
 * Any data race in the protocol is a ThreadSanitizer report and a failure.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>

#include "shm/bus_internal.h"
#include "tests/testutil.h"

#define NREC 200000ull
#define NREADERS 3

static struct bus_writer *w;
static atomic_int writer_done;
static pthread_barrier_t attached; /* readers attach before the first publish */

struct result {
	uint64_t received, lost, bad;
};

static void *writer_thread(void *arg)
{
	(void)arg;
	pthread_barrier_wait(&attached);
	struct tu_rec rec;
	for (uint64_t i = 0; i < NREC; i++) {
		tu_rec_fill(&rec, i * 7, (int64_t)i + 1);
		bus_writer_publish(w, &rec, rec.h.t_ns);
	}
	atomic_store(&writer_done, 1);
	return NULL;
}

static struct bus_reader *wrap(void)
{
	struct bus_reader *r = bus_reader_wrap(bus_writer_base(w), bus_writer_len(w),
					       bus_writer_name(w), TU_REC_TYPE,
					       sizeof(struct tu_rec), BUS_FROM_OLDEST);
	if (!r)
		fprintf(stderr, "%s\n", bus_errmsg());
	return r;
}

static void *reader_thread(void *arg)
{
	struct result *res = arg;
	struct bus_reader *r = wrap();
	pthread_barrier_wait(&attached);
	if (!r) {
		res->bad = 1;
		return NULL;
	}
	uint64_t expect = 0, polls = 0;
	int64_t deadline = bus_now_ns() + 300 * 1000000000ll;
	struct tu_rec rec;
	while (res->received + res->lost < NREC) {
		uint64_t lost;
		int got = bus_reader_next(r, &rec, &lost);
		res->lost += lost;
		expect += lost;
		if (got) {
			res->received++;
			if (!tu_rec_valid(&rec) || rec.h.seq != expect || rec.value != rec.h.seq * 7)
				res->bad++;
			expect = rec.h.seq + 1;
		} else if ((++polls & 0xffff) == 0 && bus_now_ns() > deadline) {
			fprintf(stderr, "reader: stuck at cursor %llu with %llu received + %llu lost\n",
				(unsigned long long)bus_reader_cursor(r),
				(unsigned long long)res->received, (unsigned long long)res->lost);
			res->bad++;
			break;
		}
	}
	bus_reader_close(r);
	return NULL;
}

static void *latest_thread(void *arg)
{
	struct result *res = arg;
	struct bus_reader *r = wrap();
	pthread_barrier_wait(&attached);
	if (!r) {
		res->bad = 1;
		return NULL;
	}
	uint64_t last = 0;
	struct tu_rec rec;
	while (!atomic_load(&writer_done)) {
		if (bus_reader_latest(r, &rec)) {
			res->received++;
			if (!tu_rec_valid(&rec) || rec.h.seq < last)
				res->bad++;
			last = rec.h.seq;
		}
	}
	bus_reader_close(r);
	return NULL;
}

static void test_writer_and_readers_in_threads(void **state)
{
	(void)state;
	const char *inst = tu_instance("threads");
	tu_cleanup_channel(inst, "threads");
	struct bus_writer_opts o = { .capacity = 128, .gid = (gid_t)-1 };
	w = bus_writer_open(inst, "threads", TU_REC_TYPE, sizeof(struct tu_rec), &o);
	assert_non_null(w);
	pthread_t rt[NREADERS], lt, wt;
	struct result res[NREADERS + 1] = { 0 };
	assert_int_equal(pthread_barrier_init(&attached, NULL, NREADERS + 2), 0);
	for (int i = 0; i < NREADERS; i++)
		assert_int_equal(pthread_create(&rt[i], NULL, reader_thread, &res[i]), 0);
	assert_int_equal(pthread_create(&lt, NULL, latest_thread, &res[NREADERS]), 0);
	assert_int_equal(pthread_create(&wt, NULL, writer_thread, NULL), 0);
	assert_int_equal(pthread_join(wt, NULL), 0);
	for (int i = 0; i < NREADERS; i++)
		assert_int_equal(pthread_join(rt[i], NULL), 0);
	assert_int_equal(pthread_join(lt, NULL), 0);
	for (int i = 0; i < NREADERS; i++) {
		printf("reader %d: received %llu lost %llu\n", i,
		       (unsigned long long)res[i].received, (unsigned long long)res[i].lost);
		assert_int_equal(res[i].bad, 0);
		assert_int_equal(res[i].received + res[i].lost, NREC);
	}
	assert_int_equal(res[NREADERS].bad, 0);
	assert_int_equal(pthread_barrier_destroy(&attached), 0);
	bus_writer_close(w);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_writer_and_readers_in_threads),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
