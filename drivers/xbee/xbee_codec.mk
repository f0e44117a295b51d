# drivers/xbee/xbee_codec.mk - the pure XBee codecs (API frames, receive
# frame types, the down-hole payload), shared by xbeed and rigsim.

XBEE_CODEC_SRC := drivers/xbee/xbee_frame.c drivers/xbee/xbee_rx.c drivers/xbee/downhole.c
LIBXBEE := $(LIB)/libxbee.a
LIBS += $(LIBXBEE)

$(LIBXBEE): $(patsubst %.c,$(OBJ)/%.o,$(XBEE_CODEC_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

# xbeed's serial port through io_uring (not pure: I/O).
LIBSERIAL := $(LIB)/libseriallink.a
LIBS += $(LIBSERIAL)
SERIAL_LDLIBS := -luring

$(LIBSERIAL): $(OBJ)/drivers/xbee/serial_link.o $(OBJ)/drivers/xbee/serial_speed.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

# xbeed's configuration section, in the one list every program loads
# (tools/rigsim/offline.h).
CONFIG_SCHEMA_SRC += drivers/xbee/xbeed_schema.c drivers/xbee/serial_speed.c
