# tests/xbeed/xbeed_tests.mk - xbeed's tests: its pure part (xbeed_link) on
# frames built here and Digi's vectors, and the daemon itself as a child
# process on a pty (run from the top of the tree: config/sim.ini).

$(eval $(call test_prog,test_xbeed_link,tests/xbeed/test_xbeed_link.c tests/xbeed/xbeed_testlib.c,$(LIBXBEEDLINK) $(LIBXBEE),-lm))
TESTS += test_xbeed_link

$(eval $(call test_prog,test_xbeed_proc,tests/xbeed/test_xbeed_proc.c tests/xbeed/xbeed_testlib.c,$(LIBXBEE),-lm))
$(TESTBIN)/test_xbeed_proc: | $(XBEED)
$(OBJ)/tests/xbeed/test_xbeed_proc.o: CPPFLAGS += -DXBEED_BIN='"$(XBEED)"'
TESTS += test_xbeed_proc
