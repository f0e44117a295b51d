# tools/rigsim/rigsim.mk - the rigsim program: the offline simulator (plant
# + control library in lockstep, driven by scenario files) and the emulated
# rig in real time (emu_*: the model's periodic thread playing each device
# at its wire protocol).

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

EMU_SRC := tools/rigsim/emu.c tools/rigsim/emu_xbee.c tools/rigsim/emu_pty.c \
	tools/rigsim/emu_gpio.c tools/rigsim/emu_direct.c tools/rigsim/emu_can.c
LIBEMU := $(LIB)/libemu.a
LIBS += $(LIBEMU)
EMU_LIBS := $(LIBEMU) $(LIBDRIVEEMU) $(LIBRTRUN) $(LIBXBEE) $(LIBCAN) $(LIBCANOPEN) $(LIBLOADCELL) \
	$(OFFLINE_LIBS) $(LIBBUS)
EMU_LDLIBS := $(OFFLINE_LDLIBS) $(CAN_LDLIBS) -lsystemd -lpthread

$(LIBEMU): $(patsubst %.c,$(OBJ)/%.o,$(EMU_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(RIGSIM): $(OBJ)/tools/rigsim/rigsim_main.o $(EMU_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) -Wl,-z,now $^ -o $@ $(EMU_LDLIBS)
