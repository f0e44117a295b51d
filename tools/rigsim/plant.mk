# tools/rigsim/plant.mk - the plant model library (pure C, no I/O): the
# parameters and their INI schemas, rock-bit law, dynamics, integrator,
# sensors and linearisation. Programs that load its parameters also link
# $(LIBCFG) with $(CFG_LDLIBS); everything needs -lm.

PLANT_SRC := tools/rigsim/prng.c tools/rigsim/plant_params.c tools/rigsim/plant_bit.c \
	tools/rigsim/plant_dyn.c tools/rigsim/plant_step.c tools/rigsim/plant_sensors.c \
	tools/rigsim/plant.c tools/rigsim/plant_linear.c
LIBPLANT := $(LIB)/libplant.a
PLANT_LDLIBS := -lm
LIBS += $(LIBPLANT)

$(LIBPLANT): $(patsubst %.c,$(OBJ)/%.o,$(PLANT_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^
