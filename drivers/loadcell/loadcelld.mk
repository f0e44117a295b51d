# drivers/loadcell/loadcelld.mk - the loadcelld daemon (the load cell's CAN
# frames in, the `loadcell` bus channel out) and its pure part, the core and
# the liveness judgement, as a library for the tests.
#
# The tools' libraries (liboffline for the one list of configuration
# sections, libplant) are defined by tools/*/ fragments, read after this
# one, so their paths are spelt out.

LIBLOADCELLDCORE := $(LIB)/libloadcelldcore.a
LIBS += $(LIBLOADCELLDCORE)
LOADCELLD_OBJS := $(OBJ)/drivers/loadcell/loadcelld_main.o \
	$(OBJ)/drivers/loadcell/loadcelld_daemon.o $(OBJ)/drivers/loadcell/loadcelld_link.o \
	$(OBJ)/drivers/loadcell/loadcelld_cmd.o $(OBJ)/tools/rigsim/offline_daemon.o
# In link order: daemon, core, codecs, CAN, runtime (notify, memory, group),
# the configuration list and what it names, bus.
LOADCELLD_LIBS := $(LIBLOADCELLDCORE) $(LIBLOADCELL) $(LIBCAN) $(LIBRTRUN) \
	$(LIB)/liboffline.a $(LIBCONTROL) $(LIB)/libplant.a $(LIBRTLSCHEMA) $(LIBCFG) $(LIB)/libbus.a
LOADCELLD_LDLIBS := $(CAN_LDLIBS) -linih -lsystemd -lm

LOADCELLD := $(BIN)/loadcelld
BINS += $(LOADCELLD)

$(LIBLOADCELLDCORE): $(OBJ)/drivers/loadcell/loadcelld_core.o $(OBJ)/drivers/loadcell/loadcelld_watch.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(LOADCELLD): $(LOADCELLD_OBJS) $(LOADCELLD_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(LOADCELLD_LDLIBS)
