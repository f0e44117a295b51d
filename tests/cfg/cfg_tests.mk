# tests/cfg/cfg_tests.mk - the configuration loader's tests.

$(eval $(call test_prog,test_cfg,tests/cfg/test_cfg.c,$(LIBCFG),$(CFG_LDLIBS)))
TESTS += test_cfg

# The malformed-file corpus (tests/cfg/corpus) against every program that
# reads the rig's configuration; runs from the top of the tree.
CFG_CORPUS_PROGS := $(RIGSIM) $(RTLOOP) $(XBEED) $(STEPPERD) $(SERVOD) $(LOADCELLD) $(RTCTL) \
	$(RIGTUNE) $(RIGFIT)
$(eval $(call test_prog,test_cfg_corpus,tests/cfg/test_cfg_corpus.c,,))
TESTS += test_cfg_corpus
$(TESTBIN)/test_cfg_corpus: | $(CFG_CORPUS_PROGS)
$(OBJ)/tests/cfg/test_cfg_corpus.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DRTLOOP_BIN='"$(RTLOOP)"' \
	-DXBEED_BIN='"$(XBEED)"' -DSTEPPERD_BIN='"$(STEPPERD)"' -DSERVOD_BIN='"$(SERVOD)"' \
	-DLOADCELLD_BIN='"$(LOADCELLD)"' -DRTCTL_BIN='"$(RTCTL)"' -DRIGTUNE_BIN='"$(RIGTUNE)"' \
	-DRIGFIT_BIN='"$(RIGFIT)"'

# config/rig.ini and config/sim.ini document every key of the schema list
# every program loads (unit, default, range); runs from the top of the tree.
$(eval $(call test_prog,test_cfg_docs,tests/cfg/test_cfg_docs.c,$(OFFLINE_LIBS),$(OFFLINE_LDLIBS)))
TESTS += test_cfg_docs
