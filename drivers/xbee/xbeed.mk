# drivers/xbee/xbeed.mk - the xbeed daemon (down-hole sensor's serial port in,
# the `xbee` bus channel out) and its pure part, xbeed_link, as a library
# for the tests.
#
LIBXBEEDLINK := $(LIB)/libxbeedlink.a
LIBS += $(LIBXBEEDLINK)
$(LIBXBEEDLINK): $(OBJ)/drivers/xbee/xbeed_link.o
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^
