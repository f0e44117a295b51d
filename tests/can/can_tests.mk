# tests/can/can_tests.mk - the CAN transport's tests (hub; vcan where the
# kernel has it).

$(eval $(call test_prog,test_can,tests/can/test_can.c,$(LIBCAN),$(CAN_LDLIBS)))
TESTS += test_can
TSAN_TESTS += test_can
