# rtloop/cfg.mk - the configuration loader (schema tables over inih).

LIBCFG := $(LIB)/libcfg.a
LIBS += $(LIBCFG)
CFG_LDLIBS := -linih -lm

$(LIBCFG): $(OBJ)/rtloop/cfg.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^
