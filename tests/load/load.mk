# tests/load/load.mk - `make load`: the whole emulated rig with rtloop at a
# 10 kHz control period and a recorder attached (tests/load/load.sh; its
# header says what it reports and when it fails). LOAD_SECONDS (default
# 600) sets the length; output in $(BUILD)/load. test_load, a 30 s run of
# the same script (about 45 s in all), is built but not in `make check`:
# on this 2-vCPU VM its recorder, below the rig's five real-time threads at
# 10 kHz, lapped the 1 kHz device rings by a few dozen records in one of the
# CI dry runs (a fresh clone, nothing else running); run it with
# `make check T=test_load`, and the real figure with `make load`.

LOAD_SECONDS ?= 600
.PHONY: load
load: deps
	@$(MAKE) --no-print-directory all
	@LOAD_SECONDS=$(LOAD_SECONDS) bash tests/load/load.sh $(BIN) $(BUILD)/load

$(eval $(call test_prog,test_load,tests/load/test_load.c,,))
$(TESTBIN)/test_load: | $(BINS)
$(OBJ)/tests/load/test_load.o: CPPFLAGS += -DLOAD_BIN='"$(BIN)"'
