# rtloop/control.mk - the control library (pure: no I/O, no allocation after
# ctl_controller_new): modes, WOB PI, down-hole feedback, telemetry emulation,
# supervisor and trip sequence, SSS and windup estimators, sweep, parameters.

CONTROL_SRC := $(sort $(wildcard rtloop/ctl_*.c))
LIBCONTROL := $(LIB)/libcontrol.a
LIBS += $(LIBCONTROL)
CONTROL_LDLIBS := -lm

$(LIBCONTROL): $(patsubst %.c,$(OBJ)/%.o,$(CONTROL_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^
