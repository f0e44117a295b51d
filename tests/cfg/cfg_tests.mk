# tests/cfg/cfg_tests.mk - the configuration loader's tests.

$(eval $(call test_prog,test_cfg,tests/cfg/test_cfg.c,$(LIBCFG),$(CFG_LDLIBS)))
TESTS += test_cfg
