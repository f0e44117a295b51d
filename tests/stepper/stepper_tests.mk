# tests/stepper/stepper_tests.mk - the step generator's tests.

$(eval $(call test_prog,test_dda,tests/stepper/test_dda.c,$(LIBSTEPGEN),-lm))
TESTS += test_dda
