# tests/loadcell/loadcell_tests.mk - the load cell codec's tests.

$(eval $(call test_prog,test_loadcell_codec,tests/loadcell/test_loadcell_codec.c,$(LIBLOADCELL),-lm))
TESTS += test_loadcell_codec
