# drivers/loadcell/loadcell_codec.mk - the load cell's pure frame decoder
# and tare logic, shared by loadcelld and rigsim.

LOADCELL_CODEC_SRC := drivers/loadcell/lc_frame.c drivers/loadcell/lc_tare.c
LIBLOADCELL := $(LIB)/libloadcell.a
LIBS += $(LIBLOADCELL)

$(LIBLOADCELL): $(patsubst %.c,$(OBJ)/%.o,$(LOADCELL_CODEC_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^
