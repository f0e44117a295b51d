# tests/bench/e2e.mk - `make bench-e2e`: an XBee frame written to a pty,
# to xbeed's xbee record and to the first rtloop ctl record that used it,
# beside the pty's own delivery to a blocked reader (baseline before and
# after). About 45 s. Not part of `make check`; root for SCHED_FIFO.

BENCH_E2E := $(BUILD)/bench/bench_e2e
BENCHES += $(BENCH_E2E)

$(BENCH_E2E): $(OBJ)/tests/bench/bench_e2e.o $(OBJ)/tests/bench/bench_stats.o $(LIBEMU) $(LIBXBEE) $(LIBBUS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ -lpthread -lm

.PHONY: bench-e2e
bench-e2e: $(BENCH_E2E) $(XBEED) $(RTLOOP)
	$(Q)$(BENCH_E2E) $(XBEED) $(RTLOOP)
