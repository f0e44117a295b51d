# tests/servo/servo_tests.mk - the CANopen and CiA 402 codecs' tests.

$(eval $(call test_prog,test_canopen,tests/servo/test_canopen.c,$(LIBCANOPEN)))
TESTS += test_canopen
