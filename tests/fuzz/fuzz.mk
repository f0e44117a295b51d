# tests/fuzz/fuzz.mk - libFuzzer targets (clang), built apart from the gcc
# tree into $(BUILD)/fuzz/, each with ASan and UBSan:
#   make fuzz            every target for FUZZ_SECONDS (default 30) each
#   make fuzz-long       every target for at least FUZZ_LONG_RUNS executions
# Corpora start from tests/fuzz/corpus/<target>/ and grow in $(BUILD)/fuzz/.

FUZZ_CC ?= clang
FUZZ_FLAGS := -std=gnu11 -g -O1 -D_GNU_SOURCE -I. -fsanitize=fuzzer,address,undefined \
	-fno-sanitize-recover=undefined
FUZZ_SECONDS ?= 30
FUZZ_LONG_RUNS ?= 10000000
FUZZ_DIR := $(BUILD)/fuzz

FUZZ_xbee_SRC := tests/fuzz/fuzz_xbee.c $(XBEE_CODEC_SRC)
FUZZ_xbee_LIBS := -lm
FUZZ_can_SRC := tests/fuzz/fuzz_can.c $(SERVO_CODEC_SRC) $(LOADCELL_CODEC_SRC) drivers/can/can_error.c
FUZZ_can_LIBS := -lm
FUZZ_cfg_SRC := tests/fuzz/fuzz_cfg.c rtloop/cfg.c $(PLANT_SRC) $(CONTROL_SRC) $(RIGSIM_SRC)
FUZZ_cfg_LIBS := -linih -lm
FUZZ_TARGETS := xbee can cfg

$(FUZZ_DIR)/fuzz_%: FORCE_FUZZ
	@mkdir -p $(@D)
	$(say) FUZZCC $@
	$(Q)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_$*_SRC) -o $@ $(FUZZ_$*_LIBS)

.PHONY: fuzz fuzz-long FORCE_FUZZ
FORCE_FUZZ:

fuzz: $(addprefix $(FUZZ_DIR)/fuzz_,$(FUZZ_TARGETS))
	@set -e; for t in $(FUZZ_TARGETS); do \
		mkdir -p $(FUZZ_DIR)/corpus-$$t; \
		echo "=== fuzz_$$t for $(FUZZ_SECONDS) s"; \
		$(FUZZ_DIR)/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
			$(FUZZ_DIR)/corpus-$$t tests/fuzz/corpus/$$t 2>&1 | \
			grep -E 'stat::number_of_executed_units|ERROR|SUMMARY|Done' ; \
		test $${PIPESTATUS[0]} -eq 0; \
	done

fuzz-long: $(addprefix $(FUZZ_DIR)/fuzz_,$(FUZZ_TARGETS))
	@set -e; for t in $(FUZZ_TARGETS); do \
		mkdir -p $(FUZZ_DIR)/corpus-$$t; \
		echo "=== fuzz_$$t for $(FUZZ_LONG_RUNS) runs"; \
		$(FUZZ_DIR)/fuzz_$$t -runs=$(FUZZ_LONG_RUNS) -print_final_stats=1 \
			$(FUZZ_DIR)/corpus-$$t tests/fuzz/corpus/$$t 2>&1 | \
			grep -E 'stat::number_of_executed_units|ERROR|SUMMARY|Done' ; \
		test $${PIPESTATUS[0]} -eq 0; \
	done
