/*
 * test_bus_perm.c - what a reader and a second writer cannot do: a reader
 * that writes through its mapping dies with SIGSEGV, and cannot make the
 * mapping writable; a second writer process on a live channel is refused
 * with the holder's pid, and succeeds once the first one is gone.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include "shm/bus_internal.h"
#include "tests/testutil.h"

static struct bus_writer *open_writer(const char *inst)
{
	tu_cleanup_channel(inst, "perm");
	struct bus_writer *w =
		bus_writer_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), NULL);
	if (!w)
		fprintf(stderr, "%s\n", bus_errmsg());
	assert_non_null(w);
	return w;
}

static void test_reader_writing_its_mapping_dies_with_sigsegv(void **state)
{
	(void)state;
	const char *inst = tu_instance("segv");
	struct bus_writer *w = open_writer(inst);
	struct tu_rec rec;
	tu_rec_fill(&rec, 0, bus_now_ns());
	bus_writer_publish(w, &rec, rec.h.t_ns);
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		/* the kernel's verdict, not cmocka's (or a sanitizer's) handler */
		struct sigaction dfl = { .sa_handler = SIG_DFL };
		if (sigaction(SIGSEGV, &dfl, NULL) < 0)
			_exit(4);
		struct bus_reader *r = bus_reader_open(inst, "perm", TU_REC_TYPE,
						       sizeof(struct tu_rec), BUS_FROM_HEAD);
		if (!r)
			_exit(2);
		volatile uint64_t *p = (volatile uint64_t *)(uintptr_t)bus_reader_base(r);
		p[64] = 42; /* the heartbeat line: must fault */
		_exit(3);   /* reached only if the write went through */
	}
	int st = tu_wait_child(pid, 10000);
	assert_true(WIFSIGNALED(st));
	assert_int_equal(WTERMSIG(st), SIGSEGV);
	/* and the segment is intact */
	struct bus_reader *r =
		bus_reader_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), BUS_FROM_OLDEST);
	assert_non_null(r);
	assert_int_equal(bus_reader_next(r, &rec, NULL), 1);
	assert_true(tu_rec_valid(&rec));
	bus_reader_close(r);
	bus_writer_close(w);
}

static void test_reader_cannot_make_its_mapping_writable(void **state)
{
	(void)state;
	const char *inst = tu_instance("mprot");
	struct bus_writer *w = open_writer(inst);
	struct bus_reader *r =
		bus_reader_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), BUS_FROM_HEAD);
	assert_non_null(r);
	void *base = (void *)(uintptr_t)bus_reader_base(r);
	assert_int_equal(mprotect(base, 4096, PROT_READ | PROT_WRITE), -1);
	assert_int_equal(errno, EACCES);
	bus_reader_close(r);
	bus_writer_close(w);
}

static void test_second_writer_process_refused_while_first_lives(void **state)
{
	(void)state;
	const char *inst = tu_instance("second");
	struct bus_writer *w = open_writer(inst);
	int fds[2];
	assert_int_equal(pipe(fds), 0);
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		struct bus_writer *w2 =
			bus_writer_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), NULL);
		char msg[320];
		snprintf(msg, sizeof msg, "%d %s", w2 ? 0 : errno, w2 ? "" : bus_errmsg());
		tu_write_all(fds[1], msg, sizeof msg);
		_exit(0);
	}
	char msg[320];
	tu_read_all(fds[0], msg, sizeof msg);
	assert_int_equal(tu_wait_child(pid, 10000), 0);
	char want[64];
	snprintf(want, sizeof want, "another writer (pid %d)", (int)getpid());
	assert_int_equal(atoi(msg), EBUSY);
	if (!strstr(msg, want))
		fail_msg("refusal \"%s\" does not name the holder (%s)", msg, want);
	/* the refused writer changed nothing */
	assert_int_equal(bus_writer_epoch(w), 1);
	bus_writer_close(w);

	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		struct bus_writer *w2 =
			bus_writer_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), NULL);
		_exit(w2 && bus_writer_epoch(w2) == 2 ? 0 : 1);
	}
	assert_int_equal(tu_wait_child(pid, 10000), 0);
	close(fds[0]);
	close(fds[1]);
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_reader_writing_its_mapping_dies_with_sigsegv),
		cmocka_unit_test(test_reader_cannot_make_its_mapping_writable),
		cmocka_unit_test(test_second_writer_process_refused_while_first_lives),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
