# tests/rigtune/rigtune_tests.mk - rigtune's tests (cmocka): the numerics of
# libtune (margins, Padé, Nyquist, closed-loop poles, the rig loop, the
# paper's table, design and D-decomposition, JSON) and the program itself.

TUNE_TEST_LIBS := $(TUNE_LIBS) $(LIBBUS)
TUNE_TEST_LDLIBS := $(TUNE_LDLIBS)
TUNE_FIXTURE := tests/rigtune/tune_fixture.c tests/rigtune/json_min.c tests/rigtune/rigtune_exec.c

TUNE_TESTS := test_tune_margins test_tune_pade test_tune_nyquist test_tune_clpoles \
	test_tune_rig test_tune_paper test_tune_design test_tune_json test_rigtune_cli

$(foreach t,$(TUNE_TESTS),$(eval $(call test_prog,$(t),tests/rigtune/$(t).c $(TUNE_FIXTURE),$(TUNE_TEST_LIBS),$(TUNE_TEST_LDLIBS))))

# The program tests run the binary of this build (build/ or build/san/):
# test_rigtune_cli its interface, test_rigtune_outputs what region and
# envelope write (and the no-design case, the plots), test_rigtune_freq what
# bode and nyquist write, both through rigtune_outputs_lib.
$(OBJ)/tests/rigtune/test_rigtune_cli.o: CPPFLAGS += -DRIGTUNE_BIN='"$(RIGTUNE)"'
$(TESTBIN)/test_rigtune_cli: | $(RIGTUNE)
RO_TESTS := test_rigtune_outputs test_rigtune_freq
$(foreach t,$(RO_TESTS),$(eval $(call test_prog,$(t),tests/rigtune/$(t).c tests/rigtune/rigtune_outputs_lib.c $(TUNE_FIXTURE),$(TUNE_TEST_LIBS),$(TUNE_TEST_LDLIBS))))
$(OBJ)/tests/rigtune/rigtune_outputs_lib.o: CPPFLAGS += -DRIGTUNE_BIN='"$(RIGTUNE)"'
$(foreach t,$(RO_TESTS),$(eval $(TESTBIN)/$(t): | $(RIGTUNE)))
TESTS += $(RO_TESTS)

TESTS += $(TUNE_TESTS)

# The design loop through the programs: rigtune's JSON design run offline,
# and rigtune's verdicts against simulations started near equilibrium.
$(eval $(call test_prog,test_design_loop,tests/rigtune/test_design_loop.c tests/rigtune/json_min.c,))
$(TESTBIN)/test_design_loop: | $(RIGTUNE) $(RIGSIM)
$(OBJ)/tests/rigtune/test_design_loop.o: CPPFLAGS += -DRIGTUNE_BIN='"$(RIGTUNE)"' -DRIGSIM_BIN='"$(RIGSIM)"'
TESTS += test_design_loop
