/*
 * bench_util.h - process plumbing shared by the parts of `make bench-bus`:
 * the 56-byte benchmark record, the shared control block, CPU pinning and
 * real-time scheduling, child processes, bounded waits.
 *
 * Invariants
 *  - Every child is created by bench_spawn() and ends in bench_wait_all() or
 *    bench_kill_all(): it is reaped, and killed first if anything failed,
 *    timed out or the user interrupted. A child also dies with its parent
 *    (PR_SET_PDEATHSIG), so none is ever left spinning on a CPU.
 *  - Children report through the shared control block only; the parent reads
 *    it after reaping them (waitpid orders the child's stores before the
 *    parent's loads), so result fields are plain.
 *  - Every run starts after a rest of BENCH_REST_NS and is sized to spin
 *    for about BENCH_BUSY_NS at most: a SCHED_FIFO spinner that runs ~1 s
 *    without sleeping is stopped ~50 ms by the kernel's real-time throttling,
 *    which would measure the kernel's policy, not the bus. (bench_bus.c
 *    warns if a throughput run took much longer than planned.)
 *  - Every spin-wait is bounded by the run's deadline.
 */
#ifndef RTRIG_TESTS_BENCH_UTIL_H
#define RTRIG_TESTS_BENCH_UTIL_H

#include <stdalign.h>
#include <stdatomic.h>
#include <stdint.h>
#include <sys/types.h>

#include "shm/bus.h"
#include "shm/bus_types.h"
#include "tests/bench/bench_stats.h"

#define BENCH_CPU_WRITER 0
#define BENCH_CPU_READER 1
#define BENCH_MAX_READERS 3
/* Below threaded interrupt handlers (priority 50) so a spinner never
 * starves the machine's own interrupt work. */
#define BENCH_RT_PRIO 40
#define BENCH_RING_SLOTS 1024u     /* bus capacity and ck_ring size */
#define BENCH_BUSY_NS 400000000LL  /* planned longest run */
#define BENCH_REST_NS 100000000LL  /* rest before every run */
#define BENCH_REC_TYPE BUS_TYPE_BENCH /* record type id of the bench channel */

/* The realistic record: head + 4 payload words = 56 bytes, so a bus slot
 * (8-byte sequence word + record) is exactly one cache line. */
struct bench_rec {
	struct bus_rec_head h;
	uint64_t v[4];
};
_Static_assert(sizeof(struct bench_rec) == 56, "benchmark record is 56 bytes");

#define BENCH_MIX 0x9e3779b97f4a7c15ull

/* Payload of record seq: every reader checks it, so a torn or misplaced
 * record is counted (bad), not silently timed. */
static inline void bench_rec_fill(struct bench_rec *r, uint64_t seq)
{
	r->h.seq = seq;
	r->h.pad0 = 0;
	for (int j = 0; j < 4; j++)
		r->v[j] = seq * BENCH_MIX + (uint64_t)j;
}

static inline int bench_rec_ok(const struct bench_rec *r, uint64_t seq)
{
	return r->h.seq == seq && r->v[0] == seq * BENCH_MIX && r->v[1] == seq * BENCH_MIX + 1u &&
	       r->v[2] == seq * BENCH_MIX + 2u && r->v[3] == seq * BENCH_MIX + 3u;
}

static inline void bench_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
	__builtin_ia32_pause();
#elif defined(__aarch64__)
	__asm__ __volatile__("yield");
#endif
}

/* What one child did; written by that child only, read by the parent after
 * reaping it. */
struct bench_party {
	int policy;        /* SCHED_FIFO or SCHED_OTHER, as obtained */
	int fifo_errno;    /* why SCHED_FIFO was refused; 0 if obtained or not asked */
	uint64_t received; /* records received / delivered / published */
	uint64_t lost;     /* records the bus reported lost */
	uint64_t bad;      /* records that failed bench_rec_ok() */
	int64_t t_start_ns;
	int64_t t_end_ns;
	/* noise probe: stalls > BENCH_STALL_NS seen by a pinned spinner */
	uint64_t stalls;
	int64_t stalled_ns, max_stall_ns;
};

struct bench_ctl {
	int64_t deadline_ns; /* CLOCK_MONOTONIC; every child gives up after it */
	/* Readers that have attached and are polling; written by readers
	 * (release), read by the writer (acquire). */
	alignas(64) _Atomic uint32_t ready;
	/* The hardware floor's one shared line, alone in it. */
	alignas(64) _Atomic uint64_t pingpong;
	alignas(64) struct bench_party writer;
	struct bench_party reader[BENCH_MAX_READERS];
};

/* Child side: print "bench_bus: <message>" to stderr and _exit(1). */
void bench_child_fail(const char *fmt, ...) __attribute__((noreturn, format(printf, 1, 2)));

/* Parent side: print "bench_bus: <message>" to stderr. Returns -1. */
int bench_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* A MAP_SHARED anonymous, prefaulted mapping that children inherit at the
 * same address; NULL with a message on failure. */
void *bench_shared_map(size_t len, const char *what);
void bench_shared_unmap(void *p, size_t len);

/* Pins the calling process to cpu (failing the child if that is impossible)
 * and, if want_fifo, asks for SCHED_FIFO at BENCH_RT_PRIO; records what it
 * got in *p. */
void bench_child_sched(int cpu, int want_fifo, struct bench_party *p, const char *role);

/* Parent: block the signals the parent waits for (SIGCHLD, SIGINT, SIGTERM,
 * SIGHUP); children get the original mask back. Returns 0 or -1. */
int bench_signals_init(void);

/* Parent: forks a child that runs fn(arg) and exits 0 if it returned 0.
 * Returns 0, or -1 (then every child is killed and reaped). */
int bench_spawn(const char *role, int (*fn)(void *), void *arg);

/* Parent: waits for every child until deadline_ns. 0 when all exited 0;
 * -1 when one failed or the deadline passed; -2 when SIGINT/SIGTERM/SIGHUP
 * arrived. On any non-zero return every child has been killed and reaped. */
int bench_wait_all(int64_t deadline_ns);

/* Parent: SIGKILLs and reaps every child still alive. */
void bench_kill_all(void);

/* True once bench_wait_all() returned -2. */
int bench_interrupted(void);

/* Sleeps ns (relative, CLOCK_MONOTONIC), resuming after signals. */
void bench_sleep_ns(int64_t ns);

/* Child: sleeps in 100 us steps until *word >= v (acquire, pairs with the
 * reader side's release store or increment of ready); fails the child at
 * the deadline. */
void bench_wait_word(const struct bench_ctl *c, _Atomic uint32_t *word, uint32_t v,
		     const char *role, const char *what);

/* Child: fails the child if the run's deadline passed. */
void bench_check_deadline(const struct bench_ctl *c, const char *role, const char *what);

/* Parent: one process of a run. */
struct bench_role {
	const char *name;          /* "bus reader 2": used in every message */
	int (*fn)(void *);         /* the child's body; 0 = success */
	void *arg;
	struct bench_party *party; /* where it records its scheduling */
	int fifo;                  /* whether it asks for SCHED_FIFO */
};

/*
 * Parent: rests BENCH_REST_NS (so the real-time budget recovers),
 * clears *c, gives the children timeout_ns, starts every role and waits for
 * all of them. 0, or non-zero as bench_wait_all() (everything reaped).
 * On success tallies the roles' scheduling for bench_sched_summary().
 */
int bench_run(struct bench_ctl *c, int64_t timeout_ns, const struct bench_role *roles, int n);

/* What the runs obtained: children that asked for SCHED_FIFO and got it,
 * that were refused (and the last errno), and that ran SCHED_OTHER by
 * design. */
void bench_sched_summary(int *fifo_got, int *fifo_refused, int *refused_errno, int *other);

/* One latency run: statistics of the one-way samples and the accounting. */
struct bench_lat {
	struct bench_pct pct;
	uint64_t received, lost, bad;
};

/* One throughput run. */
struct bench_tp {
	int nreaders;
	double writer_ns;                     /* per publish / enqueue */
	double rx_mrec_s[BENCH_MAX_READERS];  /* received / (last - writer's first) */
	double loss_pct[BENCH_MAX_READERS];   /* lost / published */
	uint64_t bad[BENCH_MAX_READERS];
};

/* Parent: fills *out from the parties of a finished throughput run of n
 * records. */
void bench_tp_from_ctl(const struct bench_ctl *c, int nreaders, uint64_t n, struct bench_tp *out);

/* bench_floor.c: one pinned SCHED_FIFO spinner per CPU for duration_ns,
 * counting the gaps between consecutive clock reads longer than
 * BENCH_STALL_NS (interrupts, the hypervisor taking the CPU): the noise under
 * every tail below. Results in c->writer (CPU 0) and c->reader[0] (CPU 1).
 * 0 or -1. */
#define BENCH_STALL_NS 5000
int bench_noise_run(struct bench_ctl *c, int64_t duration_ns);

/* bench_floor.c: n cache-line round trips between CPU 0 and CPU 1; *out is
 * the one-way latency (round trip / 2). samples holds n values. 0 or -1. */
int bench_floor_run(struct bench_ctl *c, int64_t *samples, size_t n, struct bench_pct *out);

/* bench_ckring.c: ck_ring SPSC in a shared mapping, paced latency (n
 * samples into samples, one record every >= period_ns) and throughput (n
 * records, all delivered). 0 or -1. */
int bench_ck_latency(struct bench_ctl *c, int64_t *samples, size_t n, int64_t period_ns,
		     struct bench_lat *out);
int bench_ck_throughput(struct bench_ctl *c, uint64_t n, struct bench_tp *out);

#endif
