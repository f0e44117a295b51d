# tests/rtloop/control_tests.mk - unit tests of the control library.
# Each links the library, the config loader (for schema defaults) and the bus
# library (tests/testutil.o uses it).

CTL_TEST_LIBS := $(LIBCONTROL) $(LIBCFG) $(LIBBUS)
CTL_TEST_LDLIBS := $(CFG_LDLIBS) -lm
CTL_TESTLIB := tests/rtloop/ctl_testlib.c

CTL_TESTS := test_ctl_telemetry test_ctl_wob_pi test_ctl_supervisor test_ctl_trip \
	test_ctl_sss test_ctl_modes test_ctl_feedback test_ctl_windup test_ctl_sweep \
	test_ctl_params

$(foreach t,$(CTL_TESTS),$(eval $(call test_prog,$(t),tests/rtloop/$(t).c $(CTL_TESTLIB),$(CTL_TEST_LIBS),$(CTL_TEST_LDLIBS))))

# Counts heap calls around ctl_controller_step(): the allocator is wrapped.
$(eval $(call test_prog,test_ctl_noalloc,tests/rtloop/test_ctl_noalloc.c tests/alloc_count.c $(CTL_TESTLIB),$(CTL_TEST_LIBS),$(CTL_TEST_LDLIBS) $(ALLOC_WRAP)))

TESTS += $(CTL_TESTS) test_ctl_noalloc
