# tests/rig/rig_tests.mk - the emulated rig as processes: rigsim in real
# time alone, then with the drivers (xbeed, stepperd) and rtloop, compared
# with rigsim's ground truth. They run from the top of the tree
# (config/sim.ini) and use the programs in build/bin.

RIG_HARNESS := tests/rig/rig_harness.c tests/rig/rig_truth.c
RIG_TEST_LIBS := $(EMU_LIBS)
RIG_TEST_LDLIBS := $(EMU_LDLIBS)

$(eval $(call test_prog,test_rig_emu,tests/rig/test_rig_emu.c $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS)))
TESTS += test_rig_emu
$(TESTBIN)/test_rig_emu: | $(RIGSIM)
$(OBJ)/tests/rig/test_rig_emu.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"'

$(eval $(call test_prog,test_rig_xbeed,tests/rig/test_rig_xbeed.c $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS)))
TESTS += test_rig_xbeed
$(TESTBIN)/test_rig_xbeed: | $(RIGSIM) $(XBEED)
$(OBJ)/tests/rig/test_rig_xbeed.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DXBEED_BIN='"$(XBEED)"'

$(eval $(call test_prog,test_rig_stepperd,tests/rig/test_rig_stepperd.c $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS)))
TESTS += test_rig_stepperd
$(TESTBIN)/test_rig_stepperd: | $(RIGSIM) $(STEPPERD)
$(OBJ)/tests/rig/test_rig_stepperd.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DSTEPPERD_BIN='"$(STEPPERD)"'

$(eval $(call test_prog,test_rig_full,tests/rig/test_rig_full.c $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS)))
TESTS += test_rig_full
$(TESTBIN)/test_rig_full: | $(RIGSIM) $(XBEED) $(STEPPERD) $(RTLOOP) $(SERVOD) $(LOADCELLD)
$(OBJ)/tests/rig/test_rig_full.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DXBEED_BIN='"$(XBEED)"' \
	-DSTEPPERD_BIN='"$(STEPPERD)"' -DRTLOOP_BIN='"$(RTLOOP)"' -DSERVOD_BIN='"$(SERVOD)"' \
	-DLOADCELLD_BIN='"$(LOADCELLD)"'

$(eval $(call test_prog,test_rig_scenario,tests/rig/test_rig_scenario.c $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS)))
TESTS += test_rig_scenario
$(TESTBIN)/test_rig_scenario: | $(RIGSIM) $(XBEED) $(STEPPERD) $(RTLOOP) $(SERVOD) $(LOADCELLD)
$(OBJ)/tests/rig/test_rig_scenario.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DXBEED_BIN='"$(XBEED)"' \
	-DSTEPPERD_BIN='"$(STEPPERD)"' -DRTLOOP_BIN='"$(RTLOOP)"' -DSERVOD_BIN='"$(SERVOD)"' \
	-DLOADCELLD_BIN='"$(LOADCELLD)"'

# test_rig_can (servod) and test_rig_loadcell (loadcelld) on rigsim's CAN
# devices, through their fixture rig_can_fx.
RIG_CAN_TESTS := test_rig_can test_rig_loadcell
$(foreach t,$(RIG_CAN_TESTS),$(eval $(call test_prog,$(t),tests/rig/$(t).c tests/rig/rig_can_fx.c $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS))))
TESTS += $(RIG_CAN_TESTS)
$(foreach t,$(RIG_CAN_TESTS),$(eval $(TESTBIN)/$(t): | $(RIGSIM) $(SERVOD) $(LOADCELLD) $(STEPPERD)))
$(OBJ)/tests/rig/rig_can_fx.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DSERVOD_BIN='"$(SERVOD)"' \
	-DLOADCELLD_BIN='"$(LOADCELLD)"' -DSTEPPERD_BIN='"$(STEPPERD)"'

# test_rig_faults: the run in its file, the rig, the faults and the
# recording's check in its kit (rig_faults.h), which starts the programs
RIG_FAULTS := tests/rig/rig_faults.c tests/rig/rig_faults_break.c tests/rig/rig_faults_rec.c
$(eval $(call test_prog,test_rig_faults,tests/rig/test_rig_faults.c $(RIG_FAULTS) $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS)))
TESTS += test_rig_faults
$(TESTBIN)/test_rig_faults: | $(RIGSIM) $(XBEED) $(STEPPERD) $(RTLOOP) $(SERVOD) $(LOADCELLD) $(RTCTL)
$(OBJ)/tests/rig/rig_faults.o $(OBJ)/tests/rig/rig_faults_break.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DXBEED_BIN='"$(XBEED)"' \
	-DSTEPPERD_BIN='"$(STEPPERD)"' -DRTLOOP_BIN='"$(RTLOOP)"' -DSERVOD_BIN='"$(SERVOD)"' \
	-DLOADCELLD_BIN='"$(LOADCELLD)"' -DRTCTL_BIN='"$(RTCTL)"'

# test_rig_rtctl: rtctl against the full rig (servod and loadcelld on the
# CAN hub), with tests/rtctl's command runner
$(eval $(call test_prog,test_rig_rtctl,tests/rig/test_rig_rtctl.c tests/rtctl/rtctl_testlib.c $(RIG_HARNESS),$(RIG_TEST_LIBS),$(RIG_TEST_LDLIBS)))
TESTS += test_rig_rtctl
$(TESTBIN)/test_rig_rtctl: | $(RIGSIM) $(XBEED) $(STEPPERD) $(RTLOOP) $(SERVOD) $(LOADCELLD) $(RTCTL)
$(OBJ)/tests/rig/test_rig_rtctl.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DXBEED_BIN='"$(XBEED)"' \
	-DSTEPPERD_BIN='"$(STEPPERD)"' -DRTLOOP_BIN='"$(RTLOOP)"' -DSERVOD_BIN='"$(SERVOD)"' \
	-DLOADCELLD_BIN='"$(LOADCELLD)"' -DRTCTL_BIN='"$(RTCTL)"'
