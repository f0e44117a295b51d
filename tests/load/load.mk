# tests/load/load.mk - `make load`: the whole emulated rig with rtloop at a
# 10 kHz control period and a recorder attached (tests/load/load.sh; its
# header says what it reports and when it fails). LOAD_SECONDS (default
# 600) sets the length; output in $(BUILD)/load.

LOAD_SECONDS ?= 600
.PHONY: load
load: deps
	@$(MAKE) --no-print-directory all
	@LOAD_SECONDS=$(LOAD_SECONDS) bash tests/load/load.sh $(BIN) $(BUILD)/load

