# tests/servod/servod_tests.mk - the emulated drive on byte-exact frames,
# servod's master logic against it in one process (no I/O), and servod as
# a process on a CAN hub with the drive played by the test.
# They run from the top of the tree (config/sim.ini).

# the emulated drive: its communication, its SDO objects and PDO mapping,
# its CiA 402 behaviour; drive_emu_frames.c is their shared raw-frame side
DRIVE_EMU_FRAMES := tests/servod/drive_emu_frames.c

$(eval $(call test_prog,test_drive_emu,tests/servod/test_drive_emu.c $(DRIVE_EMU_FRAMES),$(LIBDRIVEEMU) $(LIB)/libcanopen.a,-lm))
TESTS += test_drive_emu

$(eval $(call test_prog,test_drive_emu_sdo,tests/servod/test_drive_emu_sdo.c $(DRIVE_EMU_FRAMES),$(LIBDRIVEEMU) $(LIB)/libcanopen.a,-lm))
TESTS += test_drive_emu_sdo

$(eval $(call test_prog,test_drive_emu_402,tests/servod/test_drive_emu_402.c $(DRIVE_EMU_FRAMES),$(LIBDRIVEEMU) $(LIB)/libcanopen.a,-lm))
TESTS += test_drive_emu_402

# servod's master logic: start-up, command and stop; its faults
# (servod_master_sim.c: the shared one-process simulation)
SERVOD_MASTER_SIM := tests/servod/servod_master_sim.c

$(eval $(call test_prog,test_servod_master,tests/servod/test_servod_master.c $(SERVOD_MASTER_SIM),$(LIBSERVOD) $(LIBDRIVEEMU) $(LIB)/libcanopen.a $(LIB)/libcan.a,-luring -lm))
TESTS += test_servod_master

$(eval $(call test_prog,test_servod_master_faults,tests/servod/test_servod_master_faults.c $(SERVOD_MASTER_SIM),$(LIBSERVOD) $(LIBDRIVEEMU) $(LIB)/libcanopen.a $(LIB)/libcan.a,-luring -lm))
TESTS += test_servod_master_faults

# servod as a process: the hub in a thread, the drive played by the test
# (servod_proc_rig.c, which spawns SERVOD_BIN); normal running, and faults.
SERVOD_PROC_RIG := tests/servod/servod_proc_rig.c
$(OBJ)/tests/servod/servod_proc_rig.o: CPPFLAGS += -DSERVOD_BIN='"$(SERVOD)"'

$(eval $(call test_prog,test_servod_proc,tests/servod/test_servod_proc.c $(SERVOD_PROC_RIG),$(LIBDRIVEEMU) $(LIB)/libcanopen.a $(LIB)/libcan.a,-luring -lm))
$(TESTBIN)/test_servod_proc: | $(SERVOD)
TESTS += test_servod_proc

$(eval $(call test_prog,test_servod_proc_faults,tests/servod/test_servod_proc_faults.c $(SERVOD_PROC_RIG),$(LIBDRIVEEMU) $(LIB)/libcanopen.a $(LIB)/libcan.a,-luring -lm))
$(TESTBIN)/test_servod_proc_faults: | $(SERVOD)
TESTS += test_servod_proc_faults
