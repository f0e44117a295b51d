# tools/rigfit/rigfit.mk - rigfit: the rock-bit law fit to sweep plateaus,
# plateau detection in recordings, stick-slip severity and the free-decay
# analysis. libfit holds everything but main, so the tests link it too.

FIT_SRC := tools/rigfit/fit_csv.c tools/rigfit/fit_map.c tools/rigfit/fit_law.c \
	tools/rigfit/fit_plateau.c tools/rigfit/fit_segment.c tools/rigfit/fit_period.c \
	tools/rigfit/fit_severity.c tools/rigfit/fit_decay.c tools/rigfit/fit_dsine.c \
	tools/rigfit/fit_plot.c tools/rigfit/fit_cli.c tools/rigfit/fit_report.c \
	tools/rigfit/fit_cli_law.c tools/rigfit/fit_cli_severity.c tools/rigfit/fit_cli_decay.c
LIBFIT := $(LIB)/libfit.a
LIBS += $(LIBFIT)
GSL_LDLIBS := -lgsl -lgslcblas -lm
# rigfit loads configurations through rigsim's offline_config_load and uses
# rtloop's SSS estimator. tools/rigsim's fragments are read after this one
# (tools/*/*.mk in name order), so their $(OFFLINE_LIBS) is not defined yet
# here: the same list, by file name.
FIT_LIBS := $(LIBFIT) $(LIB)/liboffline.a $(LIBCONTROL) $(LIB)/libplant.a $(LIBRTLSCHEMA) $(LIBCFG)
FIT_LDLIBS := $(GSL_LDLIBS) $(CFG_LDLIBS) -lm
RIGFIT := $(BIN)/rigfit
BINS += $(RIGFIT)

$(LIBFIT): $(patsubst %.c,$(OBJ)/%.o,$(FIT_SRC))
	@mkdir -p $(@D)
	$(say) AR $@
	$(Q)$(AR) rcs $@ $^

$(RIGFIT): $(OBJ)/tools/rigfit/rigfit_main.o $(FIT_LIBS) $(LIBRTRUN)
	@mkdir -p $(@D)
	$(say) LINK $@
	$(Q)$(CC) $(LDFLAGS) $^ -o $@ $(FIT_LDLIBS)
