# drivers/loadcell/loadcelld.mk - loadcelld's pure part, the core and the
# liveness judgement, as a library (the daemon and its tests link it).

LIBLOADCELLDCORE := $(LIB)/libloadcelldcore.a
LIBS += $(LIBLOADCELLDCORE)

$(LIBLOADCELLDCORE): $(OBJ)/drivers/loadcell/loadcelld_core.o $(OBJ)/drivers/loadcell/loadcelld_watch.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^
