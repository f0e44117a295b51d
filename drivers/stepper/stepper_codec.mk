# drivers/stepper/stepper_codec.mk - the pure step generator, shared by
# stepperd's pulse thread and its tests.

STEPPER_CODEC_SRC := drivers/stepper/dda.c
LIBSTEPGEN := $(LIB)/libstepgen.a
LIBS += $(LIBSTEPGEN)

$(LIBSTEPGEN): $(patsubst %.c,$(OBJ)/%.o,$(STEPPER_CODEC_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^
