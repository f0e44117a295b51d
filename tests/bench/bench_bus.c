/*
 * bench_bus.c - `make bench-bus`: the bus's one-way latency and throughput
 * across processes, against ck_ring's SPSC ring and a bare cache-line
 * ping-pong (the hardware floor), on CPU 0 (writer) and CPU 1 (readers).
 * Prints the machine facts, one table, and the targets with
 * met / NOT met.
 *
 * What is measured
 *  - latency: the writer publishes one record at least every LAT_PERIOD_NS
 *    (spinning between), stamped t_ns = CLOCK_MONOTONIC just before
 *    publishing; one reader busy-polls bus_reader_next() and takes
 *    now - t_ns. ck_ring: the same with enqueue/dequeue. The floor, bus and
 *    ck_ring latencies are measured in LAT_ROUNDS interleaved rounds, so
 *    each ratio compares measurements made seconds apart, not a minute.
 *  - throughput: the writer publishes TP_RECORDS records as fast as it can;
 *    each reader counts received and lost. Medians of TP_RUNS runs.
 *
 * Invariants
 *  - Every channel is named under the instance "bench<pid>" and unlinked
 *    (bus_unlink) after its run, on success and on failure.
 *  - Nothing is tuned to pass: the targets are printed next to what was
 *    measured, and every record a reader takes is checked (seq and payload),
 *    received + lost must equal what the writer published.
 *  - Exit status: 0 when every run ran and every record checked out (targets
 *    met or not), 1 on any failure, 130 when interrupted.
 */
#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <unistd.h>

#include "tests/bench/bench_busrun.h"
#include "tests/bench/bench_machine.h"
#include "tests/bench/bench_stats.h"
#include "tests/bench/bench_util.h"

#define LAT_SAMPLES 1000000u /* per kind (floor, bus, ck_ring), over all rounds */
#define LAT_ROUNDS 5
#define LAT_ROUND (LAT_SAMPLES / LAT_ROUNDS) /* 200000 x 2 us: one BENCH_BUSY_NS */
#define NOISE_NS 300000000LL
#define PROBE_SAMPLES 50000u /* placement probe: round trips before every run */
#define PROBE_SPREAD 1.30    /* max / min probe beyond which ratios are unreliable */
#define TP_RUNS 5

/* The targets. */
#define TARGET_TP_RATIO 1.00  /* bus rx (1 reader) / ck_ring delivered, at least */
#define TARGET_LAT_RATIO 2.00 /* bus p50 / floor p50, at most */
#define TARGET_PUB_RATIO 1.10 /* ns per publish, 3 readers / 1 reader, at most */



/* ---- placement probe ---------------------------------------------------- */

/*
 * On a virtual machine the host may move the two vCPUs relative to each
 * other (same core, same CCX, other CCX): the cost of moving a cache line
 * between CPU 0 and CPU 1 then changes several-fold, under every number of
 * the table. A short ping-pong before every run records it, so runs made on
 * different placements are not silently compared.
 */
enum phase { PH_LAT, PH_BUS_TP0, PH_CK_TP = PH_BUS_TP0 + 4, PH_N };

static const char *const phase_name[PH_N] = {
	"latency rounds (their floor)", "bus tp, 0 readers", "bus tp, 1 reader",
	"bus tp, 2 readers",		"bus tp, 3 readers", "ck_ring tp",
};

struct probe_log {
	int n;
	int64_t min, max; /* one-way p50 of the probes, ns */
};

static struct probe_log probes[PH_N];

static void probe_note(enum phase ph, const struct bench_pct *p)
{
	struct probe_log *l = &probes[ph];
	if (l->n == 0 || p->p50 < l->min)
		l->min = p->p50;
	if (l->n == 0 || p->p50 > l->max)
		l->max = p->p50;
	l->n++;
}

static int probe(struct bench_ctl *c, int64_t *samples, enum phase ph)
{
	struct bench_pct p;
	int rc = bench_floor_run(c, samples, PROBE_SAMPLES, &p);
	if (rc == 0)
		probe_note(ph, &p);
	return rc;
}

/* Prints the probes; returns max / min over all of them. */
static double print_probes(void)
{
	int64_t lo = probes[0].min, hi = probes[0].max;
	printf("\nplacement: one-way p50 of the floor ping-pong, ns: in each latency round, and "
	       "%u round trips just before each throughput run\n",
	       PROBE_SAMPLES);
	for (int i = 0; i < PH_N; i++) {
		const struct probe_log *l = &probes[i];
		if (l->min < lo)
			lo = l->min;
		if (l->max > hi)
			hi = l->max;
		char v[48];
		if (l->min == l->max)
			snprintf(v, sizeof v, "%lld", (long long)l->min);
		else
			snprintf(v, sizeof v, "%lld..%lld", (long long)l->min, (long long)l->max);
		printf("%s%s %s", i % 3 == 0 ? "  " : " | ", phase_name[i], v);
		if (i % 3 == 2 || i == PH_N - 1)
			printf("\n");
	}
	double spread = (double)hi / (double)(lo > 0 ? lo : 1);
	if (spread > PROBE_SPREAD)
		printf("  WARNING: it changed from %lld to %lld ns during the benchmark: the host "
		       "moved the vCPUs, so the ratios below compare runs made on different "
		       "placements: run it again\n",
		       (long long)lo, (long long)hi);
	else
		printf("  stable: every probe within %.2fx of the others\n", spread);
	return spread;
}

/* ---- report ------------------------------------------------------------ */

/* Medians over runs of one throughput configuration. */
struct tp_summary {
	int nreaders;
	double writer_ns, writer_ns_min, writer_ns_max;
	double rx[BENCH_MAX_READERS], loss[BENCH_MAX_READERS];
	uint64_t bad;
};

static void summarise(const struct bench_tp *runs, int nruns, struct tp_summary *s)
{
	double v[TP_RUNS];
	*s = (struct tp_summary){ .nreaders = runs[0].nreaders };
	for (int i = 0; i < nruns; i++)
		v[i] = runs[i].writer_ns;
	s->writer_ns = bench_median(v, (size_t)nruns); /* sorts v */
	s->writer_ns_min = v[0];
	s->writer_ns_max = v[nruns - 1];
	for (int j = 0; j < s->nreaders; j++) {
		for (int i = 0; i < nruns; i++)
			v[i] = runs[i].rx_mrec_s[j];
		s->rx[j] = bench_median(v, (size_t)nruns);
		for (int i = 0; i < nruns; i++)
			v[i] = runs[i].loss_pct[j];
		s->loss[j] = bench_median(v, (size_t)nruns);
		for (int i = 0; i < nruns; i++)
			s->bad += runs[i].bad[j];
	}
}

static void print_lat(const char *name, const struct bench_pct *p, const char *lost,
		      const char *bad)
{
	printf("  %-24s %7lld %7lld %7lld %7lld %9lld %8.1f  %8s %5s\n", name,
	       (long long)p->min, (long long)p->p50, (long long)p->p99, (long long)p->p999,
	       (long long)p->max, p->mean, lost, bad);
}

static void print_tp(const char *name, const struct tp_summary *s, const char *reader,
		     const char *loss_note)
{
	printf("  %-20s %7.2f %7.2f %6.2f %6.2f", name, 1e3 / s->writer_ns, s->writer_ns,
	       s->writer_ns_min, s->writer_ns_max);
	if (s->nreaders == 0)
		printf("   (none)\n");
	for (int j = 0; j < s->nreaders; j++) {
		char loss[32];
		if (loss_note)
			snprintf(loss, sizeof loss, "%s", loss_note);
		else
			snprintf(loss, sizeof loss, "%.2f", s->loss[j]);
		if (j > 0)
			printf("  %-20s %7s %7s %6s %6s", "", "", "", "", "");
		printf("   %-9s %7.2f %8s\n", reader ? reader : bench_reader_role[j] + 4, s->rx[j], loss);
	}
}

static void print_target(const char *what, const char *ratio_name, double ratio,
			 const char *cmp, double target, int met)
{
	printf("  %-22s %-34s %6.2f   target %s %.2f   %s\n", what, ratio_name, ratio, cmp,
	       target, met ? "met" : "NOT met");
}

int main(int argc, char **argv)
{
	(void)argv;
	if (argc != 1) {
		fprintf(stderr, "usage: bench_bus (no arguments; run by `make bench-bus`)\n");
		return 2;
	}
	snprintf(bench_instance, sizeof bench_instance, "bench%ld", (long)getpid());
	if (bench_signals_init() < 0)
		return 1;

	char model[256], clocksrc[128], rt_runtime[64], rt_period[64];
	int virt;
	bench_cpu_model(model, sizeof model, &virt);
	bench_read_line("/sys/devices/system/clocksource/clocksource0/current_clocksource", clocksrc,
		  sizeof clocksrc);
	bench_read_line("/proc/sys/kernel/sched_rt_runtime_us", rt_runtime, sizeof rt_runtime);
	bench_read_line("/proc/sys/kernel/sched_rt_period_us", rt_period, sizeof rt_period);
	struct utsname uts;
	if (uname(&uts) < 0) {
		bench_error("uname: %s", strerror(errno));
		snprintf(uts.release, sizeof uts.release, "unknown");
	}
	char loadavg[128];
	bench_read_line("/proc/loadavg", loadavg, sizeof loadavg);
	long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
	double clk = bench_clock_cost_ns();

	const size_t lat_bytes = sizeof(int64_t) * LAT_SAMPLES;
	struct bench_ctl *c = bench_shared_map(sizeof *c, "control block");
	int64_t *floor_s = bench_shared_map(lat_bytes, "floor samples");
	int64_t *bus_s = bench_shared_map(lat_bytes, "bus latency samples");
	int64_t *ck_s = bench_shared_map(lat_bytes, "ck_ring latency samples");
	int64_t *probe_s = bench_shared_map(sizeof(int64_t) * PROBE_SAMPLES, "probe samples");
	if (!c || !floor_s || !bus_s || !ck_s || !probe_s)
		return 1;

	struct bench_pct floor, fr[LAT_ROUNDS];
	struct bench_lat bus_lat = { 0 }, ck_lat = { 0 }, br[LAT_ROUNDS], cr[LAT_ROUNDS];
	struct bench_tp runs[4][TP_RUNS], ck_runs[TP_RUNS];
	struct tp_summary tp[4], ck;
	int rc;

	fprintf(stderr, "bench_bus: instance %s: noise probe...\n", bench_instance);
	if ((rc = bench_noise_run(c, NOISE_NS)) != 0)
		goto fail;
	struct bench_party noise[2] = { c->writer, c->reader[0] };
	for (int r = 0; r < LAT_ROUNDS; r++) {
		fprintf(stderr, "bench_bus: latency round %d of %d: floor, bus, ck_ring...\n", r + 1,
			LAT_ROUNDS);
		int64_t *fs = floor_s + (size_t)r * LAT_ROUND;
		if ((rc = bench_floor_run(c, fs, LAT_ROUND, &fr[r])) != 0 ||
		    (rc = bench_bus_latency(c, bus_s + bus_lat.received, LAT_ROUND, &br[r])) != 0 ||
		    (rc = bench_ck_latency(c, ck_s + ck_lat.received, LAT_ROUND, LAT_PERIOD_NS,
					   &cr[r])) != 0)
			goto fail;
		probe_note(PH_LAT, &fr[r]);
		bus_lat.received += br[r].received;
		bus_lat.lost += br[r].lost;
		bus_lat.bad += br[r].bad;
		ck_lat.received += cr[r].received;
		ck_lat.bad += cr[r].bad;
	}
	bench_pct_compute(floor_s, LAT_SAMPLES, &floor);
	bench_pct_scale(&floor, 2);
	bench_pct_compute(bus_s, (size_t)bus_lat.received, &bus_lat.pct);
	bench_pct_compute(ck_s, (size_t)ck_lat.received, &ck_lat.pct);
	for (int nr = 0; nr <= BENCH_MAX_READERS; nr++) {
		fprintf(stderr, "bench_bus: bus throughput, %d reader%s x %d runs...\n", nr,
			nr != 1 ? "s" : "", TP_RUNS);
		for (int i = 0; i < TP_RUNS; i++)
			if ((rc = probe(c, probe_s, (enum phase)(PH_BUS_TP0 + nr))) != 0 ||
			    (rc = bench_bus_throughput(c, nr, &runs[nr][i])) != 0)
				goto fail;
		summarise(runs[nr], TP_RUNS, &tp[nr]);
	}
	fprintf(stderr, "bench_bus: ck_ring throughput x %d runs...\n", TP_RUNS);
	for (int i = 0; i < TP_RUNS; i++)
		if ((rc = probe(c, probe_s, PH_CK_TP)) != 0 ||
		    (rc = bench_ck_throughput(c, TP_RECORDS, &ck_runs[i])) != 0)
			goto fail;
	summarise(ck_runs, TP_RUNS, &ck);

	int fifo_got, fifo_refused, fifo_errno, other;
	bench_sched_summary(&fifo_got, &fifo_refused, &fifo_errno, &other);

	/* ---- the table ---- */
	printf("\nrtrig bus benchmark (instance %s)\n\n", bench_instance);
	printf("machine\n");
	printf("  cpu            %s, %ld online CPU%s%s\n", model, ncpu, ncpu == 1 ? "" : "s",
	       virt ? ", virtual machine (hypervisor flag set)" : "");
	printf("  kernel         %s\n", uts.release);
	printf("  load           %s (/proc/loadavg at start: other work on CPUs 0-1 shows "
	       "up as cpu noise below)\n",
	       loadavg);
	printf("  clocksource    %s; one clock_gettime(CLOCK_MONOTONIC) costs %.1f ns\n",
	       clocksrc, clk);
	if (fifo_refused == 0)
		printf("  scheduling     SCHED_FIFO priority %d obtained by every process that "
		       "asked for it (%d over all runs)\n",
		       BENCH_RT_PRIO, fifo_got);
	else
		printf("  scheduling     SCHED_FIFO NOT obtained by %d of %d processes (%s): "
		       "they ran SCHED_OTHER, expect worse tails (run as root or with "
		       "CAP_SYS_NICE)\n",
		       fifo_refused, fifo_got + fifo_refused, strerror(fifo_errno));
	printf("                 writer on CPU %d, readers on CPU %d; 2 or 3 readers share "
	       "CPU %d, each yielding (sched_yield) whenever it has caught up\n",
	       BENCH_CPU_WRITER, BENCH_CPU_READER, BENCH_CPU_READER);
	if (other)
		printf("                 %d processes ran SCHED_OTHER by design\n", other);
	for (int i = 0; i < 2; i++) {
		const struct bench_party *n = &noise[i];
		double secs = (double)(n->t_end_ns - n->t_start_ns) / 1e9;
		printf("  %-14s CPU %d: a pinned %s spinner lost the CPU %.0f times/s "
		       "for > %d us, %.2f%% of the time, longest %lld us\n",
		       i == 0 ? "cpu noise" : "", i,
		       n->policy == SCHED_FIFO ? "SCHED_FIFO" : "SCHED_OTHER",
		       (double)n->stalls / secs,
		       BENCH_STALL_NS / 1000,
		       100.0 * (double)n->stalled_ns / (double)(n->t_end_ns - n->t_start_ns),
		       (long long)(n->max_stall_ns / 1000));
	}
	printf("  rt throttling  sched_rt_runtime_us %s of sched_rt_period_us %s: every run "
	       "spins about %lld ms at most, after a %lld ms rest\n",
	       rt_runtime, rt_period, BENCH_BUSY_NS / 1000000, BENCH_REST_NS / 1000000);
	printf("  record         %zu bytes (bus_rec_head + 4 x uint64); bus slot %u bytes; "
	       "rings of %u slots (ck_ring holds %u)\n",
	       sizeof(struct bench_rec), 8u + (unsigned)sizeof(struct bench_rec),
	       BENCH_RING_SLOTS, BENCH_RING_SLOTS - 1u);

	char lost[32], bad[32];
	printf("\none-way latency, ns (%u samples each, in %d interleaved rounds; one record "
	       "every >= %lld ns; floor: round trip / 2)\n",
	       LAT_SAMPLES, LAT_ROUNDS, LAT_PERIOD_NS);
	printf("  %-24s %7s %7s %7s %7s %9s %8s  %8s %5s\n", "", "min", "p50", "p99", "p99.9",
	       "max", "mean", "lost", "bad");
	snprintf(lost, sizeof lost, "%llu", (unsigned long long)bus_lat.lost);
	snprintf(bad, sizeof bad, "%llu", (unsigned long long)bus_lat.bad);
	print_lat("bus", &bus_lat.pct, lost, bad);
	snprintf(bad, sizeof bad, "%llu", (unsigned long long)ck_lat.bad);
	print_lat("ck_ring spsc", &ck_lat.pct, "-", bad);
	print_lat("floor (ping-pong / 2)", &floor, "-", "-");
	printf("  %-24s", "p50 by round");
	for (int r = 0; r < LAT_ROUNDS; r++)
		printf(" %7d", r + 1);
	printf("\n  %-24s", "  floor");
	for (int r = 0; r < LAT_ROUNDS; r++)
		printf(" %7lld", (long long)fr[r].p50);
	printf("\n  %-24s", "  bus");
	for (int r = 0; r < LAT_ROUNDS; r++)
		printf(" %7lld", (long long)br[r].pct.p50);
	printf("\n  %-24s", "  ck_ring spsc");
	for (int r = 0; r < LAT_ROUNDS; r++)
		printf(" %7lld", (long long)cr[r].pct.p50);
	printf("\n  %-24s", "  bus / floor");
	int below_floor = 0;
	for (int r = 0; r < LAT_ROUNDS; r++) {
		printf(" %7.2f", (double)br[r].pct.p50 / (double)fr[r].p50);
		below_floor |= br[r].pct.p50 < fr[r].p50 || cr[r].pct.p50 < fr[r].p50;
	}
	printf("\n");
	if (below_floor)
		printf("  WARNING: a one-way p50 below its round's floor: the placement changed "
		       "within the round, or CPU 0's and CPU 1's clocks disagree\n");

	printf("\nthroughput (%u records per run, %d runs: medians, and the spread of the "
	       "writer's cost)\n",
	       TP_RECORDS, TP_RUNS);
	printf("  %-20s %7s %21s   %-9s %7s %8s\n", "", "writer", "ns per publish", "", "rx",
	       "");
	printf("  %-20s %7s %7s %6s %6s   %-9s %7s %8s\n", "", "Mrec/s", "median", "min", "max",
	       "reader", "Mrec/s", "loss %");
	print_tp("bus, 0 readers (ref)", &tp[0], NULL, NULL);
	print_tp("bus, 1 reader", &tp[1], NULL, NULL);
	print_tp("bus, 2 readers", &tp[2], NULL, NULL);
	print_tp("bus, 3 readers", &tp[3], NULL, NULL);
	print_tp("ck_ring spsc", &ck, "consumer", "0 (all)");

	uint64_t bad_total = bus_lat.bad + ck_lat.bad + ck.bad;
	for (int nr = 1; nr <= BENCH_MAX_READERS; nr++)
		bad_total += tp[nr].bad;
	if (bad_total) {
		printf("  PROBLEM: %llu records failed their sequence/payload check\n",
		       (unsigned long long)bad_total);
		bench_problems++;
	}
	if (bus_lat.received + bus_lat.lost != LAT_SAMPLES) {
		printf("  PROBLEM: bus latency reader accounted %llu of %u records\n",
		       (unsigned long long)(bus_lat.received + bus_lat.lost), LAT_SAMPLES);
		bench_problems++;
	}

	double r_tp = tp[1].rx[0] / ck.rx[0];
	double r_lat = (double)bus_lat.pct.p50 / (double)floor.p50;
	double r_pub = tp[3].writer_ns / tp[1].writer_ns;
	double longest_ns = 0;
	for (int i = 0; i < TP_RUNS; i++) {
		for (int nr = 0; nr <= BENCH_MAX_READERS; nr++)
			if (runs[nr][i].writer_ns * TP_RECORDS > longest_ns)
				longest_ns = runs[nr][i].writer_ns * TP_RECORDS;
		if (ck_runs[i].writer_ns * TP_RECORDS > longest_ns)
			longest_ns = ck_runs[i].writer_ns * TP_RECORDS;
	}
	if (longest_ns > 2.0 * BENCH_BUSY_NS)
		printf("  WARNING: a throughput run lasted %.0f ms: real-time throttling may "
		       "have stopped it (lower TP_RECORDS)\n",
		       longest_ns / 1e6);
	const int moved = print_probes() > PROBE_SPREAD;
	printf("\ntargets%s\n", moved ? " (UNRELIABLE: the placement changed, see above)" : "");
	print_target("throughput, 1 reader", "bus rx / ck_ring delivered", r_tp, ">=",
		     TARGET_TP_RATIO, r_tp >= TARGET_TP_RATIO);
	print_target("latency p50", "bus / floor", r_lat, "<=", TARGET_LAT_RATIO,
		     r_lat <= TARGET_LAT_RATIO);
	print_target("writer publish cost", "ns per publish, 3 readers / 1", r_pub, "<=",
		     TARGET_PUB_RATIO, r_pub <= TARGET_PUB_RATIO);
	printf("\nnotes\n"
	       "  latency includes one clock read (%.0f ns); the floor includes half of one.\n"
	       "  throughput rx = records received / (reader's end - writer's first publish);\n"
	       "  the bus writer never waits (readers that fall behind lose records), ck_ring's\n"
	       "  producer waits when the ring is full (nothing lost).\n"
	       "  this machine has 2 CPUs: 2 or 3 readers take turns on CPU %d, so at any instant\n"
	       "  one reader loads the writer's lines and the others lose what passes while\n"
	       "  they wait; the 3-reader publish cost does not show what 3 readers on 3 cores\n"
	       "  would do to the writer. The 0-reader row is the writer alone, for reference;\n"
	       "  it is not part of any target.\n",
	       clk, BENCH_CPU_READER);

	bench_shared_unmap(probe_s, sizeof(int64_t) * PROBE_SAMPLES);
	bench_shared_unmap(ck_s, lat_bytes);
	bench_shared_unmap(bus_s, lat_bytes);
	bench_shared_unmap(floor_s, lat_bytes);
	bench_shared_unmap(c, sizeof *c);
	if (bench_problems) {
		fprintf(stderr, "bench_bus: %d problem(s), see above\n", bench_problems);
		return 1;
	}
	return 0;

fail:
	/* Every child is reaped and every run removed its channel already. */
	bench_kill_all();
	if (rc == -2 || bench_interrupted())
		return 130;
	fprintf(stderr, "bench_bus: stopped, nothing measured was printed\n");
	return 1;
}
