# tests/xbee/xbee_tests.mk - the XBee codecs' tests.

$(eval $(call test_prog,test_xbee_codec,tests/xbee/test_xbee_codec.c,$(LIBXBEE),-lm))
TESTS += test_xbee_codec
$(eval $(call test_prog,test_serial_link,tests/xbee/test_serial_link.c,$(LIBSERIAL),$(SERIAL_LDLIBS) -lutil))
TESTS += test_serial_link
