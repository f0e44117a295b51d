# tests/cli/cli_tests.mk - every program's command line abused (issue 9,
# "Bad input"): empty, oversized, binary and missing arguments and files,
# each answered by a clear error and the convention's exit status, never a
# crash, a hang or an echo. Uses the programs in build/bin: rigsim, the
# daemons and canhub (test_cli_abuse), rtctl (test_cli_abuse_rtctl), rigtune and rigfit
# (test_cli_abuse_tune_fit), every one through the harness cli_abuse.c,
# which names all the programs.

CLI_ABUSE_BINS := $(RIGSIM) $(RTLOOP) $(XBEED) $(STEPPERD) $(SERVOD) $(LOADCELLD) \
	$(RTCTL) $(RIGTUNE) $(RIGFIT) $(CANHUB)

$(eval $(call test_prog,test_cli_abuse,tests/cli/test_cli_abuse.c tests/cli/cli_abuse.c,,-lm))
TESTS += test_cli_abuse
$(TESTBIN)/test_cli_abuse: | $(CLI_ABUSE_BINS)

$(eval $(call test_prog,test_cli_abuse_rtctl,tests/cli/test_cli_abuse_rtctl.c tests/cli/cli_abuse.c,,-lm))
TESTS += test_cli_abuse_rtctl
$(TESTBIN)/test_cli_abuse_rtctl: | $(CLI_ABUSE_BINS)

$(eval $(call test_prog,test_cli_abuse_tune_fit,tests/cli/test_cli_abuse_tune_fit.c tests/cli/cli_abuse.c,,-lm))
TESTS += test_cli_abuse_tune_fit
$(TESTBIN)/test_cli_abuse_tune_fit: | $(CLI_ABUSE_BINS)

$(OBJ)/tests/cli/cli_abuse.o: CPPFLAGS += -DRIGSIM_BIN='"$(RIGSIM)"' -DRTLOOP_BIN='"$(RTLOOP)"' \
	-DXBEED_BIN='"$(XBEED)"' -DSTEPPERD_BIN='"$(STEPPERD)"' -DSERVOD_BIN='"$(SERVOD)"' \
	-DLOADCELLD_BIN='"$(LOADCELLD)"' -DRTCTL_BIN='"$(RTCTL)"' -DRIGTUNE_BIN='"$(RIGTUNE)"' \
	-DRIGFIT_BIN='"$(RIGFIT)"' -DCANHUB_BIN='"$(CANHUB)"'
