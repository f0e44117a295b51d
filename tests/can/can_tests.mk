# tests/can/can_tests.mk - the CAN transport's tests (hub; a vcan of their own where the
# kernel has it) and the interface's state as the hub plays it.

CAN_TESTLIB := tests/can/can_testlib.c

$(eval $(call test_prog,test_can,tests/can/test_can.c tests/can/vcan_make.c $(CAN_TESTLIB),$(LIBCAN),$(CAN_LDLIBS)))
TESTS += test_can
TSAN_TESTS += test_can

$(eval $(call test_prog,test_can_iface,tests/can/test_can_iface.c $(CAN_TESTLIB),$(LIBCAN),$(CAN_LDLIBS)))
TESTS += test_can_iface
TSAN_TESTS += test_can_iface
