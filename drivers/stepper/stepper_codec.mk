# drivers/stepper/stepper_codec.mk - the pure step generator, shared by
# stepperd's pulse thread and its tests.

STEPPER_CODEC_SRC := drivers/stepper/dda.c
LIBSTEPGEN := $(LIB)/libstepgen.a
LIBS += $(LIBSTEPGEN)

$(LIBSTEPGEN): $(patsubst %.c,$(OBJ)/%.o,$(STEPPER_CODEC_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

# The GPIO transport: libgpiod (hardware) or the emulator's virtual chip.
GPIO_PORT_SRC := drivers/stepper/gpio_hw.c drivers/stepper/gpio_virtual.c
LIBGPIOPORT := $(LIB)/libgpioport.a
LIBS += $(LIBGPIOPORT)
GPIO_LDLIBS := -lgpiod

$(LIBGPIOPORT): $(patsubst %.c,$(OBJ)/%.o,$(GPIO_PORT_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

# stepperd's configuration section, in the one list every program loads
# (tools/rigsim/offline.h).
CONFIG_SCHEMA_SRC += drivers/stepper/stepperd_schema.c
