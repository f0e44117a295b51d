# tests/rigsim/offline_tests.mk - the offline simulator's tests (they run
# from the top of the tree: config/sim.ini and config/scenarios/ are read).

$(eval $(call test_prog,test_offline,tests/rigsim/test_offline.c,$(OFFLINE_LIBS),$(OFFLINE_LDLIBS)))
$(TESTBIN)/test_offline: | $(RIGSIM)
$(OBJ)/tests/rigsim/test_offline.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"'
TESTS += test_offline
