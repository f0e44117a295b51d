/*
 * test_bus_perm.c - what a reader, a second writer and another user cannot
 * do, and every corrupt header a reader refuses:
 *  - a reader that writes through its mapping dies with SIGSEGV, and cannot
 *    make the mapping writable; a second writer process on a live channel is
 *    refused with the holder's pid, and succeeds once the first one is gone;
 *  - ownership as configured (bus_writer_opts.gid, every program's
 *    bus.group): the segment is mode 0640 in that group; as uid 65534 in a
 *    forked child (setgroups, setgid, setuid): outside the group it cannot
 *    open it at all, inside the group it reads it but can neither open it
 *    for writing, nor write its mapping (SIGSEGV), nor mprotect it writable,
 *    nor take it over as a writer; a non-root writer gives its segment a
 *    group it is a member of, and is refused, naming the group, one it is
 *    not in; a readable segment planted by another user is refused by a
 *    non-root reader unless it is in one of the reader's groups;
 *  - every header field corrupted in turn (magic, ABI version, header size,
 *    record type and size, slot size, capacity, clock, ready) and the
 *    segment truncated below its ring, below its header and to nothing:
 *    refused with EPROTO or EAGAIN and a message naming the segment and
 *    both values; restored, it is accepted again.
 * The other-uid cases need root (they are skipped with the reason without).
 */
#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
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

#define NOBODY 65534
#define OTHER 65533     /* a second unprivileged uid (a planting user) */
#define RIG_GID 54321   /* the configured group: numeric, so nobody is in it */

static bool need_root(void)
{
	if (geteuid() == 0)
		return true;
	print_message("skipped: needs root to act as uid %d in a child (setuid)\n", NOBODY);
	return false;
}

static void seg_path(char *out, size_t n, const char *name)
{
	snprintf(out, n, "/dev/shm%s", name);
}

/* What a child as uid/gid/groups managed: an exit code and a message. */
struct verdict {
	int code;
	char msg[400];
};

typedef int (*as_fn)(const char *inst, char *msg, size_t n);

/* Runs fn in a child as uid with primary gid and the supplementary groups;
 * the child's SIGSEGV stays the kernel's (code -SIGSEGV when it died of
 * one). */
static struct verdict run_as(uid_t uid, gid_t gid, const gid_t *groups, size_t ng, as_fn fn,
			     const char *inst)
{
	int p[2];
	assert_int_equal(pipe(p), 0);
	pid_t pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		close(p[0]);
		struct verdict v = { .code = 100 };
		struct sigaction dfl = { .sa_handler = SIG_DFL };
		if (sigaction(SIGSEGV, &dfl, NULL) < 0 || setgroups(ng, groups) < 0 ||
		    setgid(gid) < 0 || setuid(uid) < 0) {
			snprintf(v.msg, sizeof v.msg, "child: cannot become uid %u: %s",
				 (unsigned)uid, strerror(errno));
		} else {
			v.code = fn(inst, v.msg, sizeof v.msg);
		}
		tu_write_all(p[1], &v, sizeof v);
		_exit(0);
	}
	close(p[1]);
	struct verdict v = { .code = 0 };
	ssize_t r = read(p[0], &v, sizeof v);
	close(p[0]);
	int st = tu_wait_child(pid, 10000);
	if (st >= 0 && WIFSIGNALED(st)) {
		v.code = -WTERMSIG(st);
		snprintf(v.msg, sizeof v.msg, "killed by signal %d", WTERMSIG(st));
	} else if (r != (ssize_t)sizeof v) {
		fail_msg("child as uid %u: no verdict (wait status %d)", (unsigned)uid, st);
	}
	if (v.code == 100)
		fail_msg("%s", v.msg);
	return v;
}

static struct bus_reader *reader(const char *inst)
{
	return bus_reader_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), BUS_FROM_OLDEST);
}

/* 0: the reader attached and read the record; else errno, bus_errmsg() */
static int as_read(const char *inst, char *msg, size_t n)
{
	struct bus_reader *r = reader(inst);
	if (!r) {
		int e = errno;
		snprintf(msg, n, "%s", bus_errmsg());
		return e;
	}
	struct tu_rec rec;
	int got = bus_reader_next(r, &rec, NULL);
	snprintf(msg, n, "read %d record(s), valid %d", got, got == 1 && tu_rec_valid(&rec));
	bus_reader_close(r);
	return got == 1 && tu_rec_valid(&rec) ? 0 : 200;
}

/* errno of shm_open(O_RDWR) on the segment (0 if it was allowed) */
static int as_open_rdwr(const char *inst, char *msg, size_t n)
{
	char name[BUS_NAME_MAX];
	bus_format_name(name, inst, "perm");
	int fd = shm_open(name, O_RDWR, 0);
	if (fd >= 0) {
		close(fd);
		snprintf(msg, n, "opened %s read-write", name);
		return 0;
	}
	int e = errno;
	snprintf(msg, n, "%s: %s", name, strerror(e));
	return e;
}

/* errno of mprotect(PROT_WRITE) on a reader's mapping (0 if allowed) */
static int as_mprotect(const char *inst, char *msg, size_t n)
{
	struct bus_reader *r = reader(inst);
	if (!r) {
		snprintf(msg, n, "%s", bus_errmsg());
		return 201;
	}
	void *base = (void *)(uintptr_t)bus_reader_base(r);
	int rc = mprotect(base, 4096, PROT_READ | PROT_WRITE);
	int e = errno;
	snprintf(msg, n, "mprotect: %s", rc == 0 ? "allowed" : strerror(e));
	bus_reader_close(r);
	return rc == 0 ? 0 : e;
}

/* dies of SIGSEGV (the expected end) or returns 0 if the write went in */
static int as_write_mapping(const char *inst, char *msg, size_t n)
{
	struct bus_reader *r = reader(inst);
	if (!r) {
		snprintf(msg, n, "%s", bus_errmsg());
		return 202;
	}
	volatile uint64_t *p = (volatile uint64_t *)(uintptr_t)bus_reader_base(r);
	p[64] = 42; /* the heartbeat line */
	snprintf(msg, n, "wrote the heartbeat through a reader's mapping");
	return 0;
}

/* errno of bus_writer_open on the segment (0 if it took the channel over) */
static int as_writer(const char *inst, char *msg, size_t n)
{
	struct bus_writer *w =
		bus_writer_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), NULL);
	if (w) {
		bus_writer_close(w);
		snprintf(msg, n, "took the channel over as a writer");
		return 0;
	}
	int e = errno;
	snprintf(msg, n, "%s", bus_errmsg());
	return e;
}

/* a writer of a new channel "grp" in RIG_GID: 0 and the segment's group and
 * mode in msg, or errno and bus_errmsg() */
static int as_writer_in_group(const char *inst, char *msg, size_t n)
{
	struct bus_writer_opts o = { .capacity = 8, .gid = RIG_GID };
	struct bus_writer *w = bus_writer_open(inst, "grp", TU_REC_TYPE, sizeof(struct tu_rec), &o);
	if (!w) {
		int e = errno;
		snprintf(msg, n, "%s", bus_errmsg());
		return e;
	}
	char path[128];
	seg_path(path, sizeof path, bus_writer_name(w));
	struct stat st;
	int rc = stat(path, &st);
	snprintf(msg, n, "gid %u mode %04o uid %u", rc == 0 ? (unsigned)st.st_gid : 0u,
		 rc == 0 ? (unsigned)(st.st_mode & 07777) : 0u, rc == 0 ? (unsigned)st.st_uid : 0u);
	bus_writer_close(w);
	return rc == 0 ? 0 : 203;
}

static void expect_verdict(struct verdict v, int code, const char *want1, const char *want2,
			   const char *what)
{
	print_message("%-46s -> %d: %s\n", what, v.code, v.msg);
	if (v.code != code)
		fail_msg("%s: got %d (%s), expected %d", what, v.code, v.msg, code);
	if ((want1 && !strstr(v.msg, want1)) || (want2 && !strstr(v.msg, want2)))
		fail_msg("%s: message \"%s\" does not say \"%s\" / \"%s\"", what, v.msg,
			 want1 ? want1 : "", want2 ? want2 : "");
}

static void test_owned_as_configured_and_read_only_for_the_group(void **state)
{
	(void)state;
	if (!need_root())
		skip();
	const char *inst = tu_instance("group");
	tu_cleanup_channel(inst, "perm");
	mode_t old = umask(0);
	struct bus_writer_opts o = { .capacity = 8, .gid = RIG_GID };
	struct bus_writer *w =
		bus_writer_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), &o);
	umask(old);
	if (!w)
		fail_msg("%s", bus_errmsg());
	struct tu_rec rec;
	tu_rec_fill(&rec, 0, bus_now_ns());
	bus_writer_publish(w, &rec, rec.h.t_ns);
	char path[128];
	seg_path(path, sizeof path, bus_writer_name(w));
	struct stat st;
	assert_int_equal(stat(path, &st), 0);
	print_message("%s: uid %u gid %u mode %04o\n", path, (unsigned)st.st_uid,
		      (unsigned)st.st_gid, (unsigned)(st.st_mode & 07777));
	assert_int_equal(st.st_gid, RIG_GID);
	assert_int_equal(st.st_mode & 07777, 0640);
	assert_int_equal(st.st_uid, geteuid());

	const gid_t rig = RIG_GID;
	/* outside the group: cannot even open it */
	expect_verdict(run_as(NOBODY, NOBODY, NULL, 0, as_read, inst), EACCES, bus_writer_name(w),
		       "channel's group", "uid 65534, no group: read");
	expect_verdict(run_as(NOBODY, NOBODY, NULL, 0, as_open_rdwr, inst), EACCES, NULL, NULL,
		       "uid 65534, no group: open read-write");
	/* in the group (supplementary, then primary): reads, cannot write */
	expect_verdict(run_as(NOBODY, NOBODY, &rig, 1, as_read, inst), 0, "valid 1", NULL,
		       "uid 65534 in the group: read");
	expect_verdict(run_as(NOBODY, RIG_GID, NULL, 0, as_read, inst), 0, "valid 1", NULL,
		       "uid 65534, the group primary: read");
	expect_verdict(run_as(NOBODY, NOBODY, &rig, 1, as_open_rdwr, inst), EACCES, NULL, NULL,
		       "uid 65534 in the group: open read-write");
	expect_verdict(run_as(NOBODY, NOBODY, &rig, 1, as_mprotect, inst), EACCES, "mprotect",
		       NULL, "uid 65534 in the group: mprotect writable");
	expect_verdict(run_as(NOBODY, NOBODY, &rig, 1, as_write_mapping, inst), -SIGSEGV, NULL,
		       NULL, "uid 65534 in the group: write the mapping");
	expect_verdict(run_as(NOBODY, NOBODY, &rig, 1, as_writer, inst), EACCES,
		       bus_writer_name(w), "cannot create or open",
		       "uid 65534 in the group: take over as writer");
	/* the writer kept the channel: still its epoch, the record intact */
	assert_int_equal(bus_writer_epoch(w), 1);
	struct bus_reader *r = reader(inst);
	assert_non_null(r);
	assert_int_equal(bus_reader_next(r, &rec, NULL), 1);
	assert_true(tu_rec_valid(&rec));
	bus_reader_close(r);
	bus_writer_close(w);
}

static void test_unprivileged_writer_gives_its_group_or_is_refused(void **state)
{
	(void)state;
	if (!need_root())
		skip();
	const char *inst = tu_instance("wgrp");
	tu_cleanup_channel(inst, "grp");
	const gid_t rig = RIG_GID;
	/* a member of the group (as the rtrig user of the units is of rtrig) */
	char want[64];
	snprintf(want, sizeof want, "gid %u mode 0640 uid %u", RIG_GID, NOBODY);
	expect_verdict(run_as(NOBODY, NOBODY, &rig, 1, as_writer_in_group, inst), 0, want, NULL,
		       "uid 65534 in the group: writer in the group");
	bus_unlink(inst, "grp");
	/* not a member: refused, naming the segment, the group and the fix */
	char name[BUS_NAME_MAX];
	bus_format_name(name, inst, "grp");
	expect_verdict(run_as(NOBODY, NOBODY, NULL, 0, as_writer_in_group, inst), EPERM, name,
		       "to group 54321", "uid 65534 not in the group: writer in the group");
	assert_non_null(strstr(run_as(NOBODY, NOBODY, NULL, 0, as_writer_in_group, inst).msg,
			       "must be a member of it"));
	/* and left no segment of the wrong group behind */
	char path[128];
	seg_path(path, sizeof path, name);
	struct stat st;
	assert_int_equal(stat(path, &st), -1);
	assert_int_equal(errno, ENOENT);
}

static void test_segment_planted_by_another_user_refused(void **state)
{
	(void)state;
	if (!need_root())
		skip();
	const char *inst = tu_instance("plant");
	struct bus_writer *w = open_writer(inst);
	struct tu_rec rec;
	tu_rec_fill(&rec, 0, bus_now_ns());
	bus_writer_publish(w, &rec, rec.h.t_ns);
	bus_writer_close(w);
	/* as if uid OTHER had made it, readable by all, before the real writer */
	char path[128];
	char name[BUS_NAME_MAX];
	bus_format_name(name, inst, "perm");
	seg_path(path, sizeof path, name);
	assert_int_equal(chown(path, OTHER, OTHER), 0);
	assert_int_equal(chmod(path, 0644), 0);
	expect_verdict(run_as(NOBODY, NOBODY, NULL, 0, as_read, inst), EPERM, name,
		       "owned by uid 65533 group 65533", "uid 65534: a segment of uid 65533");
	const gid_t other = OTHER;
	expect_verdict(run_as(NOBODY, NOBODY, &other, 1, as_read, inst), 0, "valid 1", NULL,
		       "uid 65534 in its group: a segment of uid 65533");
	expect_verdict(run_as(OTHER, OTHER, NULL, 0, as_read, inst), 0, "valid 1", NULL,
		       "uid 65533: its own segment");
	/* and its writer, any other user, refuses to adopt it */
	expect_verdict(run_as(NOBODY, NOBODY, NULL, 0, as_writer, inst), EACCES, name, NULL,
		       "uid 65534: writer over a segment of uid 65533");
	assert_int_equal(unlink(path), 0);
}

/* One corruption: what to change, the errno and what the message names. */
struct corruption {
	const char *what;
	void (*apply)(struct bus_hdr *h, const char *path);
	int err;
	const char *found, *expected;
};

static void c_magic(struct bus_hdr *h, const char *p) { (void)p; h->magic = 0x1122334455667788ull; }
static void c_abi(struct bus_hdr *h, const char *p) { (void)p; h->abi_version = 7; }
static void c_hdr_size(struct bus_hdr *h, const char *p) { (void)p; h->hdr_size = 128; }
static void c_type(struct bus_hdr *h, const char *p) { (void)p; h->record_type = 0xdead; }
static void c_size(struct bus_hdr *h, const char *p) { (void)p; h->record_size = 72; }
static void c_slot(struct bus_hdr *h, const char *p) { (void)p; h->slot_size = 64; }
static void c_cap_odd(struct bus_hdr *h, const char *p) { (void)p; h->capacity = 12; }
static void c_cap_zero(struct bus_hdr *h, const char *p) { (void)p; h->capacity = 0; }
static void c_cap_big(struct bus_hdr *h, const char *p) { (void)p; h->capacity = 1u << 20; }
static void c_cap_huge(struct bus_hdr *h, const char *p) { (void)p; h->capacity = 1u << 31; }
static void c_clock(struct bus_hdr *h, const char *p) { (void)p; h->clock_id = CLOCK_REALTIME; }
static void c_ready(struct bus_hdr *h, const char *p) { (void)p; atomic_store(&h->ready, 7u); }
static void c_trunc_ring(struct bus_hdr *h, const char *p)
{
	(void)h;
	assert_int_equal(truncate(p, (off_t)sizeof(struct bus_hdr) + 3 * 128 + 5), 0);
}
static void c_trunc_hdr(struct bus_hdr *h, const char *p)
{
	(void)h;
	assert_int_equal(truncate(p, 100), 0);
}
static void c_trunc_zero(struct bus_hdr *h, const char *p)
{
	(void)h;
	assert_int_equal(truncate(p, 0), 0);
}

static void test_every_corrupt_or_truncated_header_refused(void **state)
{
	(void)state;
	const struct corruption cases[] = {
		{ "magic", c_magic, EPROTO, "magic 0x1122334455667788", "expected 0x5355424749525452" },
		{ "ABI version", c_abi, EPROTO, "ABI version 7 in segment", "1 in this program" },
		{ "header size", c_hdr_size, EPROTO, "header size 128 in segment", "256 in this program" },
		{ "record type", c_type, EPROTO, "record type 0xdead in segment", "0x7e570001 expected" },
		{ "record size", c_size, EPROTO, "record size 72 in segment", "64 expected" },
		{ "slot size", c_slot, EPROTO, "slot size 64 in segment", "128 expected" },
		{ "capacity not a power of two", c_cap_odd, EPROTO, "capacity 12 in segment",
		  "power of two >= 2" },
		{ "capacity 0", c_cap_zero, EPROTO, "capacity 0 in segment", "power of two >= 2" },
		{ "capacity beyond the object", c_cap_big, EPROTO,
		  "segment is 1280 bytes, its header (capacity 1048576 slots of 128 bytes) needs "
		  "134217984", "truncated segment or corrupt capacity" },
		{ "capacity 2^31", c_cap_huge, EPROTO, "segment is 1280 bytes",
		  "capacity 2147483648 slots of 128 bytes) needs 274877907200" },
		{ "clock id", c_clock, EPROTO, "clock id 0 in segment", "1 (CLOCK_MONOTONIC) expected" },
		{ "ready flag", c_ready, EAGAIN, "segment not ready (ready word 7", "1 once set up" },
		{ "truncated inside the ring", c_trunc_ring, EPROTO, "segment is 645 bytes",
		  "needs 1280" },
		{ "truncated inside the header", c_trunc_hdr, EAGAIN, "segment is 100 bytes",
		  "shorter than its 256-byte header" },
		{ "truncated to nothing", c_trunc_zero, EAGAIN, "segment is 0 bytes",
		  "shorter than its 256-byte header" },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		const char *inst = tu_instance("hdr");
		tu_cleanup_channel(inst, "perm");
		struct bus_writer_opts o = { .capacity = 8, .gid = (gid_t)-1 };
		struct bus_writer *w =
			bus_writer_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), &o);
		if (!w)
			fail_msg("%s", bus_errmsg());
		assert_int_equal(bus_writer_len(w), 1280); /* what the figures above assume */
		struct bus_reader *r = reader(inst);
		assert_non_null(r); /* sound before */
		bus_reader_close(r);
		char path[128];
		seg_path(path, sizeof path, bus_writer_name(w));
		struct bus_hdr saved = *(struct bus_hdr *)bus_writer_base(w);
		cases[i].apply(bus_writer_base(w), path);
		bool truncated = cases[i].apply == c_trunc_ring || cases[i].apply == c_trunc_hdr ||
				 cases[i].apply == c_trunc_zero;
		if (truncated) {
			/* the writer's mapping now reaches past the object: let go */
			bus_writer_close(w);
			w = NULL;
		}
		r = reader(inst);
		const char *msg = bus_errmsg();
		print_message("%-28s -> %s\n", cases[i].what, r ? "ACCEPTED" : msg);
		if (r)
			fail_msg("%s: a corrupt header was accepted", cases[i].what);
		if (errno != cases[i].err)
			fail_msg("%s: errno %d, expected %d (%s)", cases[i].what, errno, cases[i].err, msg);
		char name[BUS_NAME_MAX];
		bus_format_name(name, inst, "perm");
		if (!strstr(msg, name) || !strstr(msg, cases[i].found) ||
		    !strstr(msg, cases[i].expected))
			fail_msg("%s: \"%s\" does not name the segment %s, \"%s\" and \"%s\"",
				 cases[i].what, msg, name, cases[i].found, cases[i].expected);
		if (w) {
			/* restored, it is believed again: the refusal was the field's */
			*(struct bus_hdr *)bus_writer_base(w) = saved;
			r = reader(inst);
			if (!r)
				fail_msg("%s restored: %s", cases[i].what, bus_errmsg());
			bus_reader_close(r);
			bus_writer_close(w);
		} else {
			/* a writer replaces the broken segment */
			w = bus_writer_open(inst, "perm", TU_REC_TYPE, sizeof(struct tu_rec), &o);
			if (!w)
				fail_msg("%s: writer after truncation: %s", cases[i].what, bus_errmsg());
			r = reader(inst);
			assert_non_null(r);
			bus_reader_close(r);
			bus_writer_close(w);
		}
		bus_unlink(inst, "perm");
	}
}

int main(void)
{
	tu_filter_from_env();
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_reader_writing_its_mapping_dies_with_sigsegv),
		cmocka_unit_test(test_reader_cannot_make_its_mapping_writable),
		cmocka_unit_test(test_second_writer_process_refused_while_first_lives),
		cmocka_unit_test(test_owned_as_configured_and_read_only_for_the_group),
		cmocka_unit_test(test_unprivileged_writer_gives_its_group_or_is_refused),
		cmocka_unit_test(test_segment_planted_by_another_user_refused),
		cmocka_unit_test(test_every_corrupt_or_truncated_header_refused),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
