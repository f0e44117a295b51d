/*
 * test_bus_procs.c - one writer and three readers, each its own process,
 * 10^6 records at full speed and then paced: every record a reader receives
 * has a valid checksum and the next sequence number after those it received
 * or was told it lost, and for every reader received + lost = published.
 * Checksums catch torn copies; the sequence check catches a wrong lost count.
 */
#include <errno.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/testutil.h"

#define NRECORDS 1000000ull
#define NREADERS 3
#define CAPACITY 1024u

struct reader_report {
	uint64_t received;
	uint64_t lost;
	uint64_t bad_checksum;
	uint64_t bad_order;
	uint64_t empty_polls;
	int timed_out;
};

static int reader_main(const char *inst, int ready_fd, int report_fd)
{
	struct bus_reader *r =
		bus_reader_open(inst, "procs", TU_REC_TYPE, sizeof(struct tu_rec), BUS_FROM_HEAD);
	if (!r) {
		fprintf(stderr, "reader: %s\n", bus_errmsg());
		return 1;
	}
	struct reader_report rep = { 0 };
	char c = 'r';
	tu_write_all(ready_fd, &c, 1);
	uint64_t expect = bus_reader_cursor(r); /* 0: we attached before any publish */
	int64_t deadline = bus_now_ns() + 120 * 1000000000ll;
	struct tu_rec rec;
	while (rep.received + rep.lost < NRECORDS) {
		uint64_t lost;
		int got = bus_reader_next(r, &rec, &lost);
		rep.lost += lost;
		expect += lost;
		if (got == 1) {
			rep.received++;
			if (!tu_rec_valid(&rec) || rec.value != rec.h.seq * 7)
				rep.bad_checksum++;
			if (rec.h.seq != expect)
				rep.bad_order++;
			expect = rec.h.seq + 1;
		} else if ((++rep.empty_polls & 0xfff) == 0 && bus_now_ns() > deadline) {
			rep.timed_out = 1;
			break;
		}
	}
	tu_write_all(report_fd, &rep, sizeof rep);
	bus_reader_close(r);
	return 0;
}

static int writer_main(const char *inst, int go_fd)
{
	struct bus_writer_opts o = { .capacity = CAPACITY, .gid = (gid_t)-1 };
	struct bus_writer *w =
		bus_writer_open(inst, "procs", TU_REC_TYPE, sizeof(struct tu_rec), &o);
	if (!w) {
		fprintf(stderr, "writer: %s\n", bus_errmsg());
		return 1;
	}
	char c;
	tu_read_all(go_fd, &c, 1); /* the readers are attached */
	struct tu_rec rec;
	for (uint64_t i = 0; i < NRECORDS; i++) {
		/* First half flat out (lapping), second half paced (so readers
		 * also receive long runs in order). */
		if (i >= NRECORDS / 2 && i % 64 == 0)
			sched_yield();
		tu_rec_fill(&rec, i * 7, bus_now_ns());
		bus_writer_publish(w, &rec, rec.h.t_ns);
	}
	bus_writer_close(w);
	return 0;
}

static void test_one_writer_three_reader_processes(void **state)
{
	(void)state;
	const char *inst = tu_instance("procs");
	tu_cleanup_channel(inst, "procs");
	int go[2], ready[2], report[2];
	assert_int_equal(pipe(go), 0);
	assert_int_equal(pipe(ready), 0);
	assert_int_equal(pipe(report), 0);

	pid_t writer = fork();
	assert_true(writer >= 0);
	if (writer == 0)
		_exit(writer_main(inst, go[0]));
	/* wait for the segment to exist, then start the readers */
	struct bus_reader *probe = NULL;
	for (int i = 0; i < 5000 && !probe; i++) {
		probe = bus_reader_open(inst, "procs", TU_REC_TYPE, sizeof(struct tu_rec), 0);
		if (!probe)
			tu_sleep_ms(1);
	}
	assert_non_null(probe);
	bus_reader_close(probe);

	pid_t readers[NREADERS];
	for (int i = 0; i < NREADERS; i++) {
		readers[i] = fork();
		assert_true(readers[i] >= 0);
		if (readers[i] == 0)
			_exit(reader_main(inst, ready[1], report[1]));
	}
	for (int i = 0; i < NREADERS; i++) {
		char c;
		tu_read_all(ready[0], &c, 1);
	}
	char c = 'g';
	tu_write_all(go[1], &c, 1);

	int st = tu_wait_child(writer, 120000);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	uint64_t total_received = 0;
	for (int i = 0; i < NREADERS; i++) {
		st = tu_wait_child(readers[i], 130000);
		assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
		struct reader_report rep;
		tu_read_all(report[0], &rep, sizeof rep);
		printf("reader: received %llu, lost %llu (%.1f%%), bad checksum %llu, out of "
		       "order %llu\n",
		       (unsigned long long)rep.received, (unsigned long long)rep.lost,
		       100.0 * (double)rep.lost / (double)NRECORDS,
		       (unsigned long long)rep.bad_checksum, (unsigned long long)rep.bad_order);
		assert_false(rep.timed_out);
		assert_int_equal(rep.bad_checksum, 0);
		assert_int_equal(rep.bad_order, 0);
		assert_int_equal(rep.received + rep.lost, NRECORDS);
		assert_true(rep.received > 0);
		total_received += rep.received;
	}
	assert_true(total_received > 0);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_one_writer_three_reader_processes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
