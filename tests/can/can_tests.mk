# tests/can/can_tests.mk - the CAN transport's tests (hub; a vcan of their own where the
# kernel has it), the interface's state as the hub plays it, and the canhub
# program as a process.

CAN_TESTLIB := tests/can/can_testlib.c

$(eval $(call test_prog,test_can,tests/can/test_can.c tests/can/vcan_make.c $(CAN_TESTLIB),$(LIBCAN),$(CAN_LDLIBS)))
TESTS += test_can
TSAN_TESTS += test_can

$(eval $(call test_prog,test_can_iface,tests/can/test_can_iface.c $(CAN_TESTLIB),$(LIBCAN),$(CAN_LDLIBS)))
TESTS += test_can_iface
TSAN_TESTS += test_can_iface

$(eval $(call test_prog,test_canhub_proc,tests/can/test_canhub_proc.c $(CAN_TESTLIB),$(LIBCAN),$(CAN_LDLIBS)))
TESTS += test_canhub_proc
$(TESTBIN)/test_canhub_proc: | $(CANHUB)
$(OBJ)/tests/can/test_canhub_proc.o: CPPFLAGS += -DCANHUB_BIN='"$(CANHUB)"'
