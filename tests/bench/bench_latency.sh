#!/usr/bin/env bash
# tests/bench/bench_latency.sh - `make bench-latency`: the wake-up latency of
# rtloop's control thread (`rtloop --latency-test`: the daemon's real-time
# setup running the real control cycle on recorded inputs) against
# cyclictest (rt-tests), the reference of an empty periodic SCHED_FIFO
# thread, on the same period, priority and CPU, alternating, ROUNDS rounds
# of DURATION s each. Both histograms are 1 us bins up to 10 ms; p50/p99/p99.9 are
# taken from them the same way for both (the lower edge of the bin where the
# cumulative count reaches q * N; the maximum when that is in the overflow).
#
# Targets (printed as met / NOT met, never adjusted): rtloop's pooled p99.9
# within 1.1x cyclictest's; rtloop's compute time p99 under 10 us.
#
# Environment: BENCH_LAT_DURATION_S (30), BENCH_LAT_ROUNDS (3),
# BENCH_LAT_PERIOD_US (1000), BENCH_LAT_PRIORITY (80), BENCH_LAT_CPU (the
# last CPU). Needs root (SCHED_FIFO, mlockall, /dev/cpu_dma_latency).
set -euo pipefail

rtloop=${1:?usage: bench_latency.sh RTLOOP_BIN}
duration=${BENCH_LAT_DURATION_S:-30}
rounds=${BENCH_LAT_ROUNDS:-3}
period=${BENCH_LAT_PERIOD_US:-1000}
prio=${BENCH_LAT_PRIORITY:-80}
cpu=${BENCH_LAT_CPU:-$(($(nproc) - 1))}

if ! command -v cyclictest >/dev/null; then
	echo "bench-latency: cyclictest not found: install rt-tests (make deps)" >&2
	exit 1
fi
if [[ $(id -u) -ne 0 ]]; then
	echo "bench-latency: needs root (SCHED_FIFO priority $prio, mlockall, cpu_dma_latency)" >&2
	exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "bench-latency: period $period us, SCHED_FIFO priority $prio, CPU $cpu, $rounds rounds of" \
	"$duration s each tool, alternating; kernel $(uname -r), $(nproc) CPUs"
for ((r = 1; r <= rounds; r++)); do
	echo "  round $r: cyclictest ..."
	cyclictest -m -p "$prio" -a "$cpu" -t 1 -i "$period" -D "${duration}s" -q -h 10000 \
		>"$tmp/ct$r" 2>"$tmp/ct$r.err" || { cat "$tmp/ct$r.err" >&2; exit 1; }
	echo "  round $r: rtloop --latency-test ..."
	"$rtloop" --latency-test --period-us "$period" --duration "$duration" --priority "$prio" \
		--cpu "$cpu" >"$tmp/rt$r" 2>"$tmp/rt$r.err" || { cat "$tmp/rt$r.err" >&2; exit 1; }
	if grep -q DEGRADED "$tmp/rt$r" "$tmp/rt$r.err"; then
		echo "bench-latency: rtloop ran degraded:" >&2
		cat "$tmp/rt$r.err" >&2
		exit 1
	fi
done

# quantiles FILES...: "n p50 p99 p99.9 max" (us) of the pooled wake-up histograms
quantiles() {
	awk '
	/^[0-9]+ [0-9]+$/ { b = $1 + 0; c = $2 + 0; bins[b] += c; n += c; if (b > top) top = b; next }
	/^# Histogram Overflows:/ { o = $4 + 0; over += o; n += o; next }
	/^# Max Latencies:/ { m = $4 + 0; if (m > max) max = m; next }
	END {
		split("0.5 0.99 0.999", q, " ");
		printf "%d", n;
		for (i = 1; i <= 3; i++) {
			rank = q[i] * n; if (rank > int(rank)) rank = int(rank) + 1; if (rank < 1) rank = 1;
			cum = 0; v = max;
			for (b = 0; b <= top; b++) { cum += bins[b]; if (cum >= rank) { v = b; break } }
			printf " %d", v;
		}
		printf " %d\n", max;
	}' "$@"
}

# compute FILES...: "p50 p99" (us) of rtloop's pooled compute histograms (0.1 us bins)
compute() {
	awk '
	/^C [0-9]+ [0-9]+$/ { b = $2 + 0; c = $3 + 0; bins[b] += c; n += c; if (b > top) top = b; next }
	/^# Compute overflows/ { n += $NF; over += $NF }
	END {
		split("0.5 0.99", q, " ");
		for (i = 1; i <= 2; i++) {
			rank = q[i] * n; if (rank > int(rank)) rank = int(rank) + 1; if (rank < 1) rank = 1;
			cum = 0; v = -1;
			for (b = 0; b <= top; b++) { cum += bins[b]; if (cum >= rank) { v = b; break } }
			if (v < 0) printf " >%d", (top + 1) / 10; else printf " %.1f", v / 10;
		}
		printf "\n";
	}' "$@"
}

ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else if (a == 0) printf "1.00"; else printf "inf" }'; }

echo
printf '%-7s %-12s %9s %6s %6s %7s %7s %12s %12s\n' round tool cycles p50_us p99_us p99.9_us max_us \
	compute_p50 compute_p99
for ((r = 1; r <= rounds; r++)); do
	read -r n a b c m <<<"$(quantiles "$tmp/ct$r")"
	printf '%-7s %-12s %9d %6d %6d %7d %7d\n' "$r" cyclictest "$n" "$a" "$b" "$c" "$m"
	read -r n a b c m <<<"$(quantiles "$tmp/rt$r")"
	read -r cp50 cp99 <<<"$(compute "$tmp/rt$r")"
	printf '%-7s %-12s %9d %6d %6d %7d %7d %12s %12s\n' "$r" rtloop "$n" "$a" "$b" "$c" "$m" "$cp50" "$cp99"
done
read -r cn ca cb cc cm <<<"$(quantiles "$tmp"/ct[0-9]*)"
read -r rn ra rb rc rm <<<"$(quantiles "$tmp"/rt[0-9]*)"
read -r cp50 cp99 <<<"$(compute "$tmp"/rt[0-9]*)"
printf '%-7s %-12s %9d %6d %6d %7d %7d\n' all cyclictest "$cn" "$ca" "$cb" "$cc" "$cm"
printf '%-7s %-12s %9d %6d %6d %7d %7d %12s %12s\n' all rtloop "$rn" "$ra" "$rb" "$rc" "$rm" "$cp50" "$cp99"
printf '%-7s %-12s %9s %6s %6s %7s %7s\n' ratio rtloop/cyc "" "$(ratio "$ra" "$ca")" \
	"$(ratio "$rb" "$cb")" "$(ratio "$rc" "$cc")" "$(ratio "$rm" "$cm")"
echo
verdict() { if [[ $1 == 1 ]]; then echo met; else echo "NOT met"; fi; }
ok1=$(awk -v a="$rc" -v b="$cc" 'BEGIN { print (a <= 1.1 * b) ? 1 : 0 }')
ok2=$(awk -v a="$cp99" 'BEGIN { print (a != ">200" && a + 0 < 10) ? 1 : 0 }')
echo "target: rtloop wake-up p99.9 <= 1.1 x cyclictest's ($rc us vs $cc us): $(verdict "$ok1")"
echo "target: rtloop compute time p99 < 10 us ($cp99 us): $(verdict "$ok2")"
