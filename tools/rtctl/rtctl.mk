# tools/rtctl/rtctl.mk - rtctl, the operator's command-line tool: status
# and recordings from the bus (read-only), everything that changes the rig
# through rtloop's control socket. Links the whole configuration list and
# the scenario reader and plateau writer (liboffline), the control
# library's names and sweep layout (libcontrol) and the bus.

RTCTL_SRC := $(sort $(wildcard tools/rtctl/rtctl*.c))
RTCTL := $(BIN)/rtctl
BINS += $(RTCTL)

$(RTCTL): $(patsubst %.c,$(OBJ)/%.o,$(RTCTL_SRC)) $(OFFLINE_LIBS) $(LIBRTRUN) $(LIBBUS)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(OFFLINE_LDLIBS)
