# tests/fuzz/fuzz.mk - libFuzzer targets (clang), built apart from the gcc
# tree into $(BUILD)/fuzz/, each with ASan and UBSan (leaks included):
#   make fuzz            every target for FUZZ_SECONDS (default 30; CI: 20) each
#   make fuzz-long       every target for at least FUZZ_LONG_RUNS executions
#   FUZZ_TARGETS='sock can' narrows either to some targets
# Targets (each checks properties, not only survival; see its header):
#   xbee  the XBee API frame parser (whole vs byte-wise), receive types,
#         down-hole payload, encoder round trip
#   can   CANopen (NMT, heartbeat, EMCY, SDO, PDO) and CiA 402 codecs, the
#         load cell's configured frame layouts, a servod <-> drive exchange
#   cfg   the configuration loader and the scenario reader
#   sock  the control socket's request parser, then request sessions through
#         rtloop's request handling to a real controller
# Corpora start from tests/fuzz/corpus/<target>/ (xbee: Digi's vectors and
# the frames of every receive type, escaping, resynchronisation and bad
# payloads; can: one frame of each protocol; sock: request lines) plus, for
# cfg, the shipped configuration and scenarios (config/) and the malformed
# files of test_cfg_corpus (tests/cfg/corpus/), read in place; they grow in
# $(BUILD)/fuzz/;
# a finding is kept in $(BUILD)/fuzz/artifacts/ (add it to the corpus with
# its fix). Run from the top of the tree (sock reads config/sim.ini).

FUZZ_CC ?= clang
FUZZ_FLAGS := -std=gnu11 -g -O1 -D_GNU_SOURCE -I. -fsanitize=fuzzer,address,undefined \
	-fno-sanitize-recover=undefined
FUZZ_SECONDS ?= 30
FUZZ_LONG_RUNS ?= 10000000
FUZZ_DIR := $(BUILD)/fuzz

FUZZ_xbee_SRC := tests/fuzz/fuzz_xbee.c $(XBEE_CODEC_SRC)
FUZZ_xbee_LIBS := -lm
FUZZ_can_SRC := tests/fuzz/fuzz_can.c $(SERVO_CODEC_SRC) $(LOADCELL_CODEC_SRC) drivers/can/can_error.c \
	drivers/servo/drive_emu.c $(SERVOD_PURE_SRC) drivers/loadcell/loadcelld_schema.c $(CFG_SRC)
FUZZ_can_LIBS := -linih -lm
FUZZ_cfg_SRC := tests/fuzz/fuzz_cfg.c $(sort $(CFG_SRC) rtloop/rtloop_schema.c $(PLANT_SRC) $(CONTROL_SRC) \
	$(RIGSIM_SRC))
FUZZ_cfg_LIBS := -linih -lm
FUZZ_sock_SRC := tests/fuzz/fuzz_sock.c $(sort rtloop/sock_parse.c rtloop/rtloop_cmds.c \
	rtloop/rtloop_report.c rtloop/rtloop_mbox.c rtloop/rt_thread.c rtloop/rt_hist.c \
	rtloop/rt_snap.c rtloop/rt_proc.c shm/bus_common.c shm/bus_reader.c $(CFG_SRC) \
	rtloop/rtloop_schema.c $(PLANT_SRC) $(CONTROL_SRC) $(RIGSIM_SRC))
FUZZ_sock_LIBS := -linih -lm
FUZZ_TARGETS := xbee can cfg sock
FUZZ_cfg_SEEDS := config tests/cfg/corpus

$(FUZZ_DIR)/fuzz_%: FORCE_FUZZ
	@mkdir -p $(@D)
	$(say) FUZZCC $@
	$(Q)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_$*_SRC) -o $@ $(FUZZ_$*_LIBS)

.PHONY: fuzz fuzz-long fuzz-run fuzz-long-run FORCE_FUZZ
FORCE_FUZZ:

# Like check: the Debian packages first (clang and libFuzzer's runtime).
fuzz: deps
	@$(MAKE) --no-print-directory fuzz-run
fuzz-long: deps
	@$(MAKE) --no-print-directory fuzz-long-run

# One target: $(call fuzz_run,TARGET,LIBFUZZER-OPTIONS). Prints the runs,
# the executions per second and the wall time; fails on any finding
# (crash, leak, UBSan report, a property's abort) or a lost process.
define fuzz_run
	mkdir -p $(FUZZ_DIR)/corpus-$(1) $(FUZZ_DIR)/artifacts; \
	echo "=== fuzz_$(1): $(2)"; \
	t0=$$(date +%s.%N); \
	$(FUZZ_DIR)/fuzz_$(1) $(2) -print_final_stats=1 \
		-artifact_prefix=$(FUZZ_DIR)/artifacts/$(1)- \
		$(FUZZ_DIR)/corpus-$(1) $(or $(FUZZ_$(1)_SEEDS),tests/fuzz/corpus/$(1)) \
		> $(FUZZ_DIR)/fuzz_$(1).log 2>&1; \
	rc=$$?; \
	grep -E 'stat::number_of_executed_units|stat::average_exec_per_sec|ERROR|SUMMARY|check failed|Done' \
		$(FUZZ_DIR)/fuzz_$(1).log; \
	awk -v t0=$$t0 -v t1=$$(date +%s.%N) 'BEGIN { printf "    wall %.1f s\n", t1 - t0 }'; \
	if [ $$rc -ne 0 ]; then echo "fuzz_$(1): FAILED (exit $$rc; $(FUZZ_DIR)/fuzz_$(1).log," \
		"inputs in $(FUZZ_DIR)/artifacts/)"; exit 1; fi;
endef

fuzz-run: $(addprefix $(FUZZ_DIR)/fuzz_,$(FUZZ_TARGETS))
	@$(foreach t,$(FUZZ_TARGETS),$(call fuzz_run,$(t),-max_total_time=$(FUZZ_SECONDS)))

fuzz-long-run: $(addprefix $(FUZZ_DIR)/fuzz_,$(FUZZ_TARGETS))
	@$(foreach t,$(FUZZ_TARGETS),$(call fuzz_run,$(t),-runs=$(FUZZ_LONG_RUNS)))
