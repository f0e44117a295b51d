# tests/rigsim/plant_tests.mk - the plant model's unit tests (cmocka).

PLANT_TEST_LIBS := $(LIBPLANT) $(LIBCFG) $(LIBBUS)
PLANT_TEST_LDLIBS := $(CFG_LDLIBS) $(PLANT_LDLIBS)
PLANT_FIXTURE := tests/rigsim/plant_fixture.c

$(eval $(call test_prog,test_plant_law,tests/rigsim/test_plant_law.c $(PLANT_FIXTURE),$(PLANT_TEST_LIBS),$(PLANT_TEST_LDLIBS)))

# loads config/sim.ini as the programs do (every section): the offline libraries
$(eval $(call test_prog,test_plant_params,tests/rigsim/test_plant_params.c $(PLANT_FIXTURE),$(OFFLINE_LIBS),$(OFFLINE_LDLIBS)))
$(eval $(call test_prog,test_plant_facts,tests/rigsim/test_plant_facts.c $(PLANT_FIXTURE),$(PLANT_TEST_LIBS),$(PLANT_TEST_LDLIBS)))
$(eval $(call test_prog,test_plant_converge,tests/rigsim/test_plant_converge.c $(PLANT_FIXTURE),$(PLANT_TEST_LIBS),$(PLANT_TEST_LDLIBS)))
$(eval $(call test_prog,test_plant_determinism,tests/rigsim/test_plant_determinism.c $(PLANT_FIXTURE),$(PLANT_TEST_LIBS),$(PLANT_TEST_LDLIBS)))

TESTS += test_plant_law test_plant_params test_plant_facts test_plant_converge \
	test_plant_determinism
