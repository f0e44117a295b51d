# tests/stepper/stepper_tests.mk - the step generator's tests.

$(eval $(call test_prog,test_dda,tests/stepper/test_dda.c,$(LIBSTEPGEN),-lm))
TESTS += test_dda
$(eval $(call test_prog,test_gpio_port,tests/stepper/test_gpio_port.c,$(LIBGPIOPORT) $(LIBSTEPGEN),$(GPIO_LDLIBS) -lm))
TESTS += test_gpio_port
