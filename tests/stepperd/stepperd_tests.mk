# tests/stepperd/stepperd_tests.mk - stepperd's tests: the tick with a fake
# port (and its heap calls counted), the daemon against build/bin/stepperd
# with the test playing rigsim's virtual chip and rtloop's cmd channel, and
# the libgpiod path (skipped with its reason where no GPIO chip exists).
# They run from the top of the tree (config/sim.ini).

$(eval $(call test_prog,test_stepperd_pulse,tests/stepperd/test_stepperd_pulse.c tests/alloc_count.c,$(STEPPERD_LIBS),$(STEPPERD_LDLIBS) $(ALLOC_WRAP)))
TESTS += test_stepperd_pulse

# The daemon as a process; the rig plays rigsim's chip and rtloop's cmd.
SD_RIG := tests/stepperd/sd_rig.c
$(eval $(call test_prog,test_stepperd_daemon,tests/stepperd/test_stepperd_daemon.c $(SD_RIG),$(LIBBUS),-lm))
$(TESTBIN)/test_stepperd_daemon: | $(STEPPERD)
$(OBJ)/tests/stepperd/sd_rig.o: CPPFLAGS += -DSTEPPERD_BIN='"$(STEPPERD)"'
$(OBJ)/tests/stepperd/test_stepperd_hw.o: CPPFLAGS += -DSTEPPERD_BIN='"$(STEPPERD)"'
TESTS += test_stepperd_daemon

# The libgpiod path (skipped without a chip) and the refusals before start.
$(eval $(call test_prog,test_stepperd_hw,tests/stepperd/test_stepperd_hw.c tests/stepperd/gpio_sim.c $(SD_RIG),$(LIBGPIOPORT),$(GPIO_LDLIBS) -lm))
$(TESTBIN)/test_stepperd_hw: | $(STEPPERD)
TESTS += test_stepperd_hw
