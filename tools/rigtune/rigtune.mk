# tools/rigtune/rigtune.mk - rigtune: linear analysis and controller design
# for the down-hole feedback (exact delays, Nyquist, margins, D-decomposition,
# recommended design, plots through gnuplot).
#
# libtune.a holds the numerics (tune_*.c: pure functions, unit-tested in
# tests/rigtune); the program is the thin CLI (rigtune*.c) on top of it.
# Links the plant (linearisation, parameters), the control library (its
# parameter schema) and the config loader; GSL for roots, root finding,
# minimisation, matrix exponentials and eigenvalues.

TUNE_SRC := $(sort $(wildcard tools/rigtune/tune_*.c))
RIGTUNE_SRC := $(sort $(wildcard tools/rigtune/rigtune*.c))
LIBTUNE := $(LIB)/libtune.a
LIBS += $(LIBTUNE)
TUNE_LIBS := $(LIBTUNE) $(LIB)/liboffline.a $(LIBCONTROL) $(LIBPLANT) $(LIBRTLSCHEMA) $(LIBCFG)
TUNE_LDLIBS := $(CFG_LDLIBS) -lgsl -lgslcblas -lm
RIGTUNE := $(BIN)/rigtune
BINS += $(RIGTUNE)

$(LIBTUNE): $(patsubst %.c,$(OBJ)/%.o,$(TUNE_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

# The configuration is loaded through rigsim's offline_config_load (every
# section of the rig's files; liboffline by path: tools/rigsim's fragment is
# read after this one).
$(RIGTUNE): $(patsubst %.c,$(OBJ)/%.o,$(RIGTUNE_SRC)) $(TUNE_LIBS) $(LIBRTRUN)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(TUNE_LDLIBS)
