# host_sim (issue 5): robutt-sim, the firmware core compiled for Linux with
# file, SocketCAN and candump-log ports; closed-loop scenarios; plots; demo.
# docs/host-sim.md describes the layout below.
#
#   make host                    build/host/robutt-sim        (KB = knowledge/marmot, tables in build/gen)
#   make host KB=path/to/kb      build/host-<kb>/robutt-sim   (tables in build/gen-<kb>)
#   make host SANITIZE=1         the same folder name + "-asan", ASan + UBSan

HAVE_HOST := 1
HAVE_DEMO := 1
DEB_PACKAGES += libexpat1-dev libcmocka-dev
TEST_TARGETS += test-host
CHECK_TARGETS += test-host-units
BENCH_TARGETS += host-bench

HOST_DEFAULT_KB := knowledge/marmot
HOST_KB_NAME := $(notdir $(patsubst %/,%,$(KB)))
ifeq ($(patsubst %/,%,$(KB)),$(HOST_DEFAULT_KB))
HOST_GEN := $(BUILD)/gen
HOST_DIR := $(BUILD)/host
else
HOST_GEN := $(BUILD)/gen-$(HOST_KB_NAME)
HOST_DIR := $(BUILD)/host-$(HOST_KB_NAME)
endif

# The engine's maxima (firmware/include/rb_config.h) for robutt-sim: every
# base of the project fits (knowledge/marmot, the largest,
# has 62 sets, 118 cells, 241 rules, 11 behaviours, 20 output sets, 22 sets
# in a region, a stack of 10), with room. The step loops over the bound
# base's own counts, but for the clearing of the output sets' activations,
# which covers the maximum (0.5 KB a step here). The board keeps the
# compiled-in base's counts.
HOST_MAXIMA := -DRB_CFG_MAX_CLASSES=32 -DRB_CFG_MAX_INVARS=16 -DRB_CFG_MAX_SETS=64 -DRB_CFG_MAX_CELLS=512 \
  -DRB_CFG_MAX_RULES=2048 -DRB_CFG_MAX_BEHAVIOURS=64 -DRB_CFG_MAX_OUTPUTS=16 -DRB_CFG_MAX_OUTSETS=255 \
  -DRB_CFG_MAX_OBJECTS=254 -DRB_CFG_MAX_REGION_SETS=64 -DRB_CFG_MAX_STACK=16
HOST_CFLAGS := -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic -O2 -g \
  -DRB_CFG_TRACE=1 $(HOST_MAXIMA)
HOST_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
ifeq ($(SANITIZE),1)
HOST_DIR := $(HOST_DIR)-asan
HOST_CFLAGS += $(HOST_SAN) -O1
HOST_LDFLAGS := $(HOST_SAN)
endif
HOST_LIBS := -lexpat -lm

HOST_SIM := $(HOST_DIR)/robutt-sim
HOST_CORE_SRC := $(sort $(wildcard firmware/src/*.c))
HOST_SIM_SRC := $(sort $(wildcard host_sim/*.c))
# The knowledge comes from its image only (host_sim/hs_kb.h): the struct
# tables robutt_kb.c / robutt_robot.c are not linked into robutt-sim.
HOST_GEN_SRC := $(HOST_GEN)/robutt_kb_image.c
HOST_OBJ := $(patsubst firmware/src/%.c,$(HOST_DIR)/core/%.o,$(HOST_CORE_SRC)) \
  $(patsubst host_sim/%.c,$(HOST_DIR)/sim/%.o,$(HOST_SIM_SRC)) \
  $(HOST_DIR)/gen/robutt_kb_image.o
HOST_INC := -Ihost_sim -I$(HOST_GEN) -Ifirmware/include

# The default KB's tables come from `make generate` (mk/20-generate.mk:
# $(GEN_FILES) in $(GEN) = build/gen); any other KB is generated here into
# build/gen-<kb>/, so that switching KB never rewrites build/gen.
HOST_KB_FILES := $(wildcard $(KB)/*.xml) $(wildcard generator/robutt_gen/*.py generator/robutt_gen/templates/*.j2 \
  knowledge/schema/*.xsd)
ifeq ($(and $(GEN_FILES),$(filter $(GEN),$(HOST_GEN))),)
$(HOST_GEN)/.stamp-host: $(HOST_KB_FILES) | venv
	@mkdir -p $(HOST_GEN)
	$(call quiet,GEN,$(HOST_GEN))$(PY) -m robutt_gen build $(KB) -o $(HOST_GEN)
	@test -f $(HOST_GEN)/robutt_robot.h || { echo "$(KB)/kb.xml: error: robutt-sim needs a robot description" \
	  "(<robot file=...> in kb.xml): the motion chain and the CANopen master are built from it" >&2; exit 1; }
	@touch $@
$(HOST_GEN)/robutt_kb.h $(HOST_GEN)/robutt_robot.h $(HOST_GEN_SRC): $(HOST_GEN)/.stamp-host ;
endif

.PHONY: host test-host demo host-bench
host: $(HOST_SIM) ## build build/host/robutt-sim (KB=dir for another KB, SANITIZE=1 for ASan+UBSan)

$(HOST_SIM): $(HOST_OBJ)
	$(call quiet,LD,$@)$(CC) $(HOST_CFLAGS) $(HOST_LDFLAGS) -o $@ $(HOST_OBJ) $(HOST_LIBS)

$(HOST_DIR)/core/%.o: firmware/src/%.c $(HOST_GEN)/robutt_kb.h $(HOST_GEN)/robutt_robot.h
	@mkdir -p $(@D)
	$(call quiet,CC,$@)$(CC) $(HOST_CFLAGS) $(HOST_INC) -MMD -MP -c $< -o $@
# HS_KB_DIR: the folder this robutt-sim's base came from, as KB= gave it,
# so that `robutt-sim serve` watches and rebuilds that folder (not
# knowledge/<the base's name>, which another folder's base need not match)
$(HOST_DIR)/sim/%.o: host_sim/%.c $(HOST_GEN)/robutt_kb.h $(HOST_GEN)/robutt_robot.h
	@mkdir -p $(@D)
	$(call quiet,CC,$@)$(CC) $(HOST_CFLAGS) $(HOST_INC) -DHS_KB_DIR='"$(patsubst %/,%,$(KB))"' -MMD -MP -c $< -o $@
$(HOST_DIR)/gen/%.o: $(HOST_GEN)/%.c $(HOST_GEN)/robutt_kb.h
	@mkdir -p $(@D)
	$(call quiet,CC,$@)$(CC) $(HOST_CFLAGS) $(HOST_INC) -MMD -MP -c $< -o $@

-include $(wildcard $(HOST_DIR)/*/*.d)

# ---- tests: C units under ASan + UBSan (no KB needed), then pytest on
# the sanitized robutt-sim (replay vs. the float reference, every shipped
# scenario, the scenario bad-input corpus, the golden CAN log).
HT_DIR := $(BUILD)/host-test
HT_CFLAGS := -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic -g -O1 \
  $(HOST_SAN) -Ihost_sim -Ifirmware/include -DHS_CORPUS_DIR='"tests/host_sim/corpus"'
HT_UNITS := test_env_reader test_scenario test_canlog test_world
HT_LIB_test_env_reader := hs_env.c hs_env_write.c hs_diag.c hs_files.c hs_xmlraw.c
HT_LIB_test_scenario := hs_scenario.c hs_env.c hs_diag.c hs_files.c hs_xmlraw.c
HT_LIB_test_canlog := hs_canlog.c hs_diag.c hs_socketcan.c hs_files.c
HT_LIB_test_world := hs_world.c hs_task.c hs_scenario.c hs_env.c hs_diag.c hs_files.c hs_xmlraw.c

define HT_RULE
$(HT_DIR)/$(1): tests/host_sim/$(1).c $(addprefix host_sim/,$(HT_LIB_$(1))) $(wildcard host_sim/*.h)
	@mkdir -p $(HT_DIR)
	$$(call quiet,CCLD,$$@)$(CC) $(HT_CFLAGS) -o $$@ tests/host_sim/$(1).c $(addprefix host_sim/,$(HT_LIB_$(1))) -lcmocka -lexpat -lm
endef
$(foreach u,$(HT_UNITS),$(eval $(call HT_RULE,$(u))))

# units that need the generated tables (rb_snapshot_t sizes): the freshness gate
HT_KB_UNITS := test_envgate
$(HT_DIR)/test_envgate: tests/host_sim/test_envgate.c host_sim/hs_envgate.c firmware/src/rb_envlink.c \
  $(wildcard host_sim/*.h firmware/include/*.h) $(HOST_GEN)/robutt_kb.h
	@mkdir -p $(HT_DIR)
	$(call quiet,CCLD,$@)$(CC) $(HT_CFLAGS) -I$(HOST_GEN) -o $@ tests/host_sim/test_envgate.c host_sim/hs_envgate.c \
	  firmware/src/rb_envlink.c -lcmocka

.PHONY: test-host-units
test-host-units: $(addprefix $(HT_DIR)/,$(HT_UNITS) $(HT_KB_UNITS)) ## host_sim's C units alone, ASan+UBSan (make check)
	@for u in $(HT_UNITS) $(HT_KB_UNITS); do echo "== $$u"; $(HT_DIR)/$$u || exit 1; done

# The follow scenario (host_sim/scenarios/follow-person.xml) is for the
# follower knowledge (class person): its robutt-sim is built beside.
HOST_FOLLOWER_KB := knowledge/follower
test-host: venv test-host-units ## host_sim: C units (ASan+UBSan), replay vs. reference, scenarios, corpus, golden CAN log
	$(MAKE) --no-print-directory host SANITIZE=1 KB=$(KB)
	$(MAKE) --no-print-directory host SANITIZE=1 KB=$(HOST_FOLLOWER_KB)
	ROBUTT_SIM=$(HOST_DIR)-asan/robutt-sim ROBUTT_KB=$(KB) ROBUTT_BUILD=$(BUILD) \
	  ROBUTT_SIM_FOLLOWER=$(BUILD)/host-$(notdir $(HOST_FOLLOWER_KB))-asan/robutt-sim \
	  $(PY) -m pytest -q -p no:cacheprovider tests/host_sim

# ---- the demo: the paper's target + 50 obstacles run, with pictures.
DEMO_OUT := $(OUT)/demo
DEMO_SCENARIO ?= host_sim/scenarios/paper-T50-0.01.xml
demo: deps venv host ## the main job: simulate the paper's target + 50 obstacles run, plots in out/demo/
	@mkdir -p $(DEMO_OUT)
	$(HOST_SIM) run $(DEMO_SCENARIO) --trace $(DEMO_OUT)/trace.csv --result $(DEMO_OUT)/result.json \
	  --can-log $(DEMO_OUT)/can.log --html $(DEMO_OUT)/run.html; rc=$$?; test $$rc -le 4 || exit $$rc
	$(PY) host_sim/tools/plot_trajectory.py $(DEMO_SCENARIO) $(DEMO_OUT)/trace.csv -o $(DEMO_OUT)/trajectory
	$(PY) -m robutt_gen plot $(KB) -o $(DEMO_OUT)/mf
	@echo "demo: wrote $(DEMO_OUT)/run.html (the workbench page), trajectory.png, trajectory.svg, mf/, trace.csv, result.json, can.log"

# ---- figures: steps per second with plots and logs off.
host-bench: host ## figures: robutt-sim steps per second on the paper's cases (no logs, no plots)
	@sh host_sim/tools/bench.sh $(HOST_SIM)
