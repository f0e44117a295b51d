# tests/servod/servod_tests.mk - the emulated drive on byte-exact frames,
# servod's master logic against it in one process (no I/O), and servod as
# a process on a CAN hub with the drive played by the test.
# They run from the top of the tree (config/sim.ini).

$(eval $(call test_prog,test_drive_emu,tests/servod/test_drive_emu.c,$(LIBDRIVEEMU) $(LIB)/libcanopen.a,-lm))
TESTS += test_drive_emu

$(eval $(call test_prog,test_servod_master,tests/servod/test_servod_master.c,$(LIBSERVOD) $(LIBDRIVEEMU) $(LIB)/libcanopen.a $(LIB)/libcan.a,-luring -lm))
TESTS += test_servod_master

# servod as a process: the hub in a thread, the drive played by the test.
$(eval $(call test_prog,test_servod_proc,tests/servod/test_servod_proc.c,$(LIBDRIVEEMU) $(LIB)/libcanopen.a $(LIB)/libcan.a,-luring -lm))
$(TESTBIN)/test_servod_proc: | $(SERVOD)
$(OBJ)/tests/servod/test_servod_proc.o: CPPFLAGS += -DSERVOD_BIN='"$(SERVOD)"'
TESTS += test_servod_proc
