# tests/module.mk - test programs (cmocka) and benchmarks.
# TESTS run in `make check` (and SAN=1); TSAN_TESTS run in `make tsan`.

$(eval $(call test_prog,test_bus_ring,tests/shm/test_bus_ring.c,$(LIBBUS)))

TESTS += test_bus_ring
$(eval $(call test_prog,test_bus_procs,tests/shm/test_bus_procs.c,$(LIBBUS)))
$(eval $(call test_prog,test_bus_crash,tests/shm/test_bus_crash.c,$(LIBBUS_HOOKS)))
TESTS += test_bus_procs test_bus_crash
$(OBJ)/tests/shm/test_bus_crash.o: CPPFLAGS += -DBUS_TEST_HOOKS
$(eval $(call test_prog,test_bus_perm,tests/shm/test_bus_perm.c,$(LIBBUS)))
TESTS += test_bus_perm
