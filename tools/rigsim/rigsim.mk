# tools/rigsim/rigsim.mk - the rigsim program: for now the offline simulator
# (plant + control library in lockstep, driven by scenario files).

RIGSIM_SRC := tools/rigsim/scenario.c tools/rigsim/offline_config.c tools/rigsim/offline_run.c \
	tools/rigsim/offline_stats.c tools/rigsim/offline_csv.c tools/rigsim/offline_report.c \
	tools/rigsim/offline_plateaus.c tools/rigsim/emu_schema.c $(CONFIG_SCHEMA_SRC)
LIBOFFLINE := $(LIB)/liboffline.a
LIBS += $(LIBOFFLINE)
OFFLINE_LIBS := $(LIBOFFLINE) $(LIBCONTROL) $(LIBPLANT) $(LIBRTLSCHEMA) $(LIBCFG)
OFFLINE_LDLIBS := $(CFG_LDLIBS) -lm
RIGSIM := $(BIN)/rigsim
BINS += $(RIGSIM)

$(LIBOFFLINE): $(patsubst %.c,$(OBJ)/%.o,$(RIGSIM_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(RIGSIM): $(OBJ)/tools/rigsim/rigsim_main.o $(OFFLINE_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(OFFLINE_LDLIBS)
