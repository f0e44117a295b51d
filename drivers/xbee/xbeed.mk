# drivers/xbee/xbeed.mk - the xbeed daemon (down-hole sensor's serial port in,
# the `xbee` bus channel out) and its pure part, xbeed_link, as a library
# for the tests.
#
# The tools' libraries (liboffline for the one list of configuration
# sections, libplant) are defined by tools/*/ fragments, read after this
# one, so their paths are spelt out.

LIBXBEEDLINK := $(LIB)/libxbeedlink.a
LIBS += $(LIBXBEEDLINK)
XBEED_OBJS := $(OBJ)/drivers/xbee/xbeed_main.o $(OBJ)/drivers/xbee/xbeed_daemon.o \
	$(OBJ)/tools/rigsim/offline_daemon.o
# In link order: daemon, link, serial, codecs, group lookup, runtime (notify,
# memory), the configuration list and what it names, bus.
XBEED_LIBS := $(LIBXBEEDLINK) $(LIBSERIAL) $(LIBXBEE) $(LIBRTRUN) \
	$(LIB)/liboffline.a $(LIBCONTROL) $(LIB)/libplant.a $(LIBRTLSCHEMA) $(LIBCFG) $(LIB)/libbus.a
XBEED_LDLIBS := $(SERIAL_LDLIBS) -linih -lsystemd -lm

XBEED := $(BIN)/xbeed
BINS += $(XBEED)

$(LIBXBEEDLINK): $(OBJ)/drivers/xbee/xbeed_link.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(XBEED): $(XBEED_OBJS) $(XBEED_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(XBEED_LDLIBS)
