# drivers/loadcell/loadcell_codec.mk - the load cell's pure frame decoder
# and tare logic, shared by loadcelld and rigsim.

LOADCELL_CODEC_SRC := drivers/loadcell/lc_frame.c drivers/loadcell/lc_tare.c
LIBLOADCELL := $(LIB)/libloadcell.a
LIBS += $(LIBLOADCELL)

$(LIBLOADCELL): $(patsubst %.c,$(OBJ)/%.o,$(LOADCELL_CODEC_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

# loadcelld's configuration section (its layout check is lc_frame's), in the
# one list every program loads (tools/rigsim/offline.h).
CONFIG_SCHEMA_SRC += drivers/loadcell/loadcelld_schema.c drivers/loadcell/lc_frame.c
