# tests/module.mk - test programs (cmocka) and benchmarks.
# TESTS run in `make check` (and SAN=1); TSAN_TESTS run in `make tsan`.

$(eval $(call test_prog,test_bus_ring,tests/shm/test_bus_ring.c,$(LIBBUS)))

TESTS += test_bus_ring
