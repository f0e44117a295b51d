# drivers/stepper/stepperd.mk - the stepper driver daemon (stepperd): the
# pulse thread's tick (stepperd_pulse), its links to rigsim and rtloop
# (stepperd_attach), configuration (stepperd_config), lifecycle
# (stepperd_daemon) and command line (stepperd_main).
#
# The tools' libraries (liboffline: every program's schemas; libplant: the
# travel per microstep) come from tools/*/ fragments, read after this one,
# so their paths are spelt out.

STEPPERD_SRC := $(filter-out drivers/stepper/stepperd_main.c drivers/stepper/stepperd_schema.c,\
	$(sort $(wildcard drivers/stepper/stepperd_*.c)))
LIBSTEPPERD := $(LIB)/libstepperd.a
LIBS += $(LIBSTEPPERD)

# In link order: daemon, transport, generator, runtime, config loaders, bus.
STEPPERD_LIBS := $(LIBSTEPPERD) $(LIBGPIOPORT) $(LIBSTEPGEN) \
	$(LIB)/librtrun.a $(LIB)/liboffline.a $(LIB)/libcontrol.a $(LIB)/libplant.a \
	$(LIB)/librtlschema.a $(LIB)/libcfg.a $(LIB)/libbus.a
STEPPERD_LDLIBS := -lgpiod -linih -lsystemd -lm -lpthread
# bind every symbol at start: no lazy PLT resolution inside the tick
STEPPERD_LDFLAGS := -Wl,-z,now

STEPPERD := $(BIN)/stepperd
BINS += $(STEPPERD)

$(LIBSTEPPERD): $(patsubst %.c,$(OBJ)/%.o,$(STEPPERD_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(STEPPERD): $(OBJ)/drivers/stepper/stepperd_main.o $(STEPPERD_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $(STEPPERD_LDFLAGS) $^ -o $@ $(STEPPERD_LDLIBS)
