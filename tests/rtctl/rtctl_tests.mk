# tests/rtctl/rtctl_tests.mk - rtctl as the operator runs it, against the
# live emulated rig (rigsim, xbeed, stepperd, rtloop as processes on a
# private instance, through tests/rig's harness). Runs from the top of the
# tree (config/sim.ini) and uses the programs in build/bin.

$(eval $(call test_prog,test_rtctl,tests/rtctl/test_rtctl.c tests/rig/rig_harness.c,$(EMU_LIBS),$(EMU_LDLIBS)))
TESTS += test_rtctl
$(TESTBIN)/test_rtctl: | $(RIGSIM) $(XBEED) $(STEPPERD) $(RTLOOP) $(RTCTL)
$(OBJ)/tests/rtctl/test_rtctl.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DXBEED_BIN='"$(XBEED)"' \
	-DSTEPPERD_BIN='"$(STEPPERD)"' -DRTLOOP_BIN='"$(RTLOOP)"' -DRTCTL_BIN='"$(RTCTL)"'

# The recorder as a library, on writers the test plays (no rig).
$(eval $(call test_prog,test_rtctl_rec,tests/rtctl/test_rtctl_rec.c tools/rtctl/rtctl_rec.c tools/rtctl/rtctl_spool.c tools/rtctl/rtctl_chan.c,$(LIBRTLOOPD) $(LIBRTRUN),-lm))
TESTS += test_rtctl_rec
TSAN_TESTS += test_rtctl_rec # the spool's writer thread
