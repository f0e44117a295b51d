# tests/rigfit/rigfit_tests.mk - rigfit's tests. They run from the top of
# the tree: config/sim.ini, config/scenarios/ and ../shared/data/ are read;
# the identification loops run the rigsim and rigfit programs.

RF_TEST_LIBS := $(LIBFIT) $(OFFLINE_LIBS)
RF_TEST_LDLIBS := $(GSL_LDLIBS) $(OFFLINE_LDLIBS)
RF_TESTLIB := tests/rigfit/rf_testlib.c
RF_PROGS := test_fit_law test_fit_csv test_fit_plateau test_fit_signal test_fit_ident test_fit_ufrj \
	test_fit_rec test_fit_steady

$(eval $(call test_prog,test_fit_law,tests/rigfit/test_fit_law.c,$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))
$(eval $(call test_prog,test_fit_csv,tests/rigfit/test_fit_csv.c $(RF_TESTLIB),$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))
$(eval $(call test_prog,test_fit_plateau,tests/rigfit/test_fit_plateau.c,$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))
$(eval $(call test_prog,test_fit_signal,tests/rigfit/test_fit_signal.c,$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))
$(eval $(call test_prog,test_fit_ident,tests/rigfit/test_fit_ident.c $(RF_TESTLIB),$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))
$(eval $(call test_prog,test_fit_ufrj,tests/rigfit/test_fit_ufrj.c $(RF_TESTLIB),$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))
$(eval $(call test_prog,test_fit_rec,tests/rigfit/test_fit_rec.c $(RF_TESTLIB),$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))
$(eval $(call test_prog,test_fit_steady,tests/rigfit/test_fit_steady.c $(RF_TESTLIB),$(RF_TEST_LIBS),$(RF_TEST_LDLIBS)))

# the tests that run the programs need them built, and their paths
$(addprefix $(TESTBIN)/,test_fit_csv test_fit_ident test_fit_ufrj test_fit_rec test_fit_steady): \
	| $(RIGFIT) $(RIGSIM)
$(OBJ)/tests/rigfit/test_fit_csv.o $(OBJ)/tests/rigfit/test_fit_ident.o \
$(OBJ)/tests/rigfit/test_fit_ufrj.o $(OBJ)/tests/rigfit/test_fit_rec.o \
$(OBJ)/tests/rigfit/test_fit_steady.o: \
	CPPFLAGS += -DRIGFIT_BIN='"$(RIGFIT)"' -DRIGSIM_BIN='"$(RIGSIM)"'
TESTS += $(RF_PROGS)
