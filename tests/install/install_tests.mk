# tests/install/install_tests.mk - `make install` into temporary trees and
# `systemd-analyze verify` of the units; runs make from the top of the tree.

$(eval $(call test_prog,test_install,tests/install/test_install.c,,))
TESTS += test_install
$(TESTBIN)/test_install: | $(BINS)
