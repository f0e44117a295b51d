# rtloop/rtloop.mk - the real-time runtime (rt_*: periodic SCHED_FIFO
# thread, latency histograms, memory locking; generic, shared with
# stepperd later) and the rtloop daemon (rtloop_*, sock_*: bus cycle,
# control socket, sd_notify, latency test).
#
# The daemon links the offline simulator's libraries (liboffline for the
# schemas of every section and the latency test's built-in recording,
# libplant): their variables are defined by tools/*/ fragments, read after
# this one, so their paths are spelt out here.

RTRUN_SRC := $(sort $(wildcard rtloop/rt_*.c))
LIBRTRUN := $(LIB)/librtrun.a
RTLOOPD_SRC := $(filter-out rtloop/rtloop_main.c rtloop/rtloop_schema.c,\
	$(sort $(wildcard rtloop/rtloop_*.c rtloop/sock_*.c)))
LIBRTLOOPD := $(LIB)/librtloopd.a
# The [rtloop] and [bus] schema tables alone (needs only libcfg): for every
# program that validates the rig's files.
LIBRTLSCHEMA := $(LIB)/librtlschema.a
LIBS += $(LIBRTRUN) $(LIBRTLOOPD) $(LIBRTLSCHEMA)

# In link order: daemon, runtime, simulator, control, plant, schemas, config, bus.
RTLOOP_LIBS := $(LIBRTLOOPD) $(LIBRTRUN) $(LIB)/liboffline.a $(LIBCONTROL) $(LIB)/libplant.a \
	$(LIBRTLSCHEMA) $(LIBCFG) $(LIB)/libbus.a
RTLOOP_LDLIBS := -linih -lsystemd -lm
# bind every symbol at start: no lazy PLT resolution inside the cycle
RTLOOP_LDFLAGS := -Wl,-z,now

RTLOOP := $(BIN)/rtloop
BINS += $(RTLOOP)

$(LIBRTRUN): $(patsubst %.c,$(OBJ)/%.o,$(RTRUN_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(LIBRTLOOPD): $(patsubst %.c,$(OBJ)/%.o,$(RTLOOPD_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(LIBRTLSCHEMA): $(OBJ)/rtloop/rtloop_schema.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(RTLOOP): $(OBJ)/rtloop/rtloop_main.o $(RTLOOP_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $(RTLOOP_LDFLAGS) $^ -o $@ $(RTLOOP_LDLIBS)
