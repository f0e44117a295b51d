# tests/bench/latency.mk - `make bench-latency`: rtloop's control thread
# (`rtloop --latency-test`) against cyclictest (rt-tests), alternating, same
# period, priority and CPU; three rounds of 30 s each (about 3.5 minutes).
# Not part of `make check`. Needs root. BENCH_LAT_* variables in
# tests/bench/bench_latency.sh tune it.

.PHONY: bench-latency
bench-latency: $(RTLOOP)
	$(Q)bash tests/bench/bench_latency.sh $(RTLOOP)
