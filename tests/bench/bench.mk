# tests/bench/bench.mk - `make bench-bus`: the bus's cross-process latency
# and throughput against ck_ring (libck-dev) and a cache-line ping-pong.
# Built on demand only (BENCHES, not TESTS, not `all`); needs CPUs 0 and 1.

BENCH_BUS := $(BUILD)/bench/bench_bus
BENCH_BUS_SRC := tests/bench/bench_bus.c tests/bench/bench_busrun.c tests/bench/bench_ckring.c \
	tests/bench/bench_machine.c \
	tests/bench/bench_floor.c tests/bench/bench_stats.c tests/bench/bench_util.c
BENCHES += $(BENCH_BUS)

$(BENCH_BUS): $(patsubst %.c,$(OBJ)/%.o,$(BENCH_BUS_SRC)) $(LIBBUS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ -lck

.PHONY: bench-bus
bench-bus: $(BENCH_BUS)
	$(Q)$(BENCH_BUS)

# `make bench-sim`: the offline simulator's real-time factor on one core,
# beside the plant model alone.
BENCH_SIM := $(BUILD)/bench/bench_sim
BENCHES += $(BENCH_SIM)

$(BENCH_SIM): $(OBJ)/tests/bench/bench_sim.o $(OFFLINE_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(OFFLINE_LDLIBS)

.PHONY: bench-sim
bench-sim: $(BENCH_SIM)
	$(Q)$(BENCH_SIM) config/sim.ini tests/bench/bench600.scn
