# tests/emu/emu_tests.mk - rigsim's emulated rig: the device emulators alone
# (the sensor's frames read back by xbeed's parser, the virtual GPIO chip's
# edge counting and switches), then rigsim in real time as a process.

EMU_TEST_LIBS := $(EMU_LIBS)
EMU_TEST_LDLIBS := $(EMU_LDLIBS)

$(eval $(call test_prog,test_emu_xbee,tests/emu/test_emu_xbee.c,$(EMU_TEST_LIBS),$(EMU_TEST_LDLIBS)))
TESTS += test_emu_xbee

$(eval $(call test_prog,test_emu_gpio,tests/emu/test_emu_gpio.c,$(EMU_TEST_LIBS),$(EMU_TEST_LDLIBS)))
TESTS += test_emu_gpio
