# drivers/servo/servo_codec.mk - the pure CANopen and CiA 402 codecs, shared
# by servod and rigsim's emulated drive.

SERVO_CODEC_SRC := drivers/servo/canopen.c drivers/servo/cia402.c
LIBCANOPEN := $(LIB)/libcanopen.a
LIBS += $(LIBCANOPEN)

$(LIBCANOPEN): $(patsubst %.c,$(OBJ)/%.o,$(SERVO_CODEC_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

# servod's configuration section, in the one list every program loads
# (tools/rigsim/offline.h).
CONFIG_SCHEMA_SRC += drivers/servo/servod_schema.c
