# tests/demo/demo_tests.mk - a shorter `make demo` (mk/demo.sh, 90 s of
# scenario) in `make check`; runs from the top of the tree.

$(eval $(call test_prog,test_demo,tests/demo/test_demo.c,,))
TESTS += test_demo
$(TESTBIN)/test_demo: | $(BINS)
$(OBJ)/tests/demo/test_demo.o: CPPFLAGS += -DDEMO_BIN='"$(BIN)"'
