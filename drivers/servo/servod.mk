# drivers/servo/servod.mk - the top drive's CANopen master (servod): the
# SDO client (servod_sdo), the start-up list (servod_boot) and the master
# logic (servod_master), all pure, in libservod for the tests; the daemon
# (servod_daemon) and its command line (servod_main). Also the emulated
# CiA 402 drive (drive_emu, pure) in its own library for rigsim and the
# tests: LIBDRIVEEMU.
#
# The tools' libraries (liboffline: every program's schemas) come from
# tools/*/ fragments, read after this one, so their paths are spelt out.

LIBSERVOD := $(LIB)/libservod.a
LIBDRIVEEMU := $(LIB)/libdriveemu.a
LIBS += $(LIBSERVOD) $(LIBDRIVEEMU)
SERVOD_PURE_SRC := drivers/servo/servod_sdo.c drivers/servo/servod_boot.c \
	drivers/servo/servod_master.c

# In link order: daemon, master, codecs, CAN, runtime, configuration, bus.
SERVOD_LIBS := $(LIBSERVOD) $(LIB)/libcanopen.a $(LIB)/libcan.a $(LIB)/librtrun.a \
	$(LIB)/liboffline.a $(LIB)/libcontrol.a $(LIB)/libplant.a $(LIB)/librtlschema.a \
	$(LIB)/libcfg.a $(LIB)/libbus.a
SERVOD_LDLIBS := -luring -linih -lsystemd -lm

SERVOD := $(BIN)/servod
BINS += $(SERVOD)

$(LIBSERVOD): $(patsubst %.c,$(OBJ)/%.o,$(SERVOD_PURE_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(LIBDRIVEEMU): $(OBJ)/drivers/servo/drive_emu.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(SERVOD): $(OBJ)/drivers/servo/servod_main.o $(OBJ)/drivers/servo/servod_daemon.o \
		$(OBJ)/tools/rigsim/offline_daemon.o $(SERVOD_LIBS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(SERVOD_LDLIBS)
