# The inference engine: CMocka stage tests and behaviour sanity tests
# (plain, then under ASan + UBSan, then once under valgrind memcheck), and
# the agreement test against the float reference (pytest).

CORE_INC := -Ifirmware/include -I$(GEN)
CORE_SRCS := $(sort $(wildcard firmware/src/*.c))
ENGINE_SRCS := firmware/src/rb_engine.c firmware/src/rb_fuzzify.c firmware/src/rb_program.c firmware/src/rb_defuzz.c
WARN := -std=c11 -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all
ENGINE_TESTS := test_engine_stages test_behaviour_sanity
ENGINE_BIN := $(BUILD)/engine
# The stage tests' hand-computed values come from a frozen base; the
# behaviour sanity tests run on the paper's MARMOT (mk/20-generate.mk).
STAGES_KB := tests/engine/bases/stages
STAGES_GEN := $(BUILD)/gen-stages
TABLES_test_engine_stages := $(STAGES_GEN)
TABLES_test_behaviour_sanity := $(PAPER_GEN)

$(STAGES_GEN)/robutt_kb.c: $(wildcard $(STAGES_KB)/*.xml) $(GEN_INPUTS) $(VENV)/.installed
	$(call quiet,GEN,$(STAGES_GEN))$(GEN_TOOL) build $(STAGES_KB) -o $(STAGES_GEN)

DEB_PACKAGES += libcmocka-dev valgrind
TEST_TARGETS += test-engine
CHECK_TARGETS += check-agreement

.SECONDEXPANSION:
$(ENGINE_BIN)/%: tests/engine/%.c $(ENGINE_SRCS) $$(TABLES_$$*)/robutt_kb.c
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(WARN) -O2 -g -Ifirmware/include -I$(TABLES_$*) -Ifirmware/src $(ENGINE_SRCS) $(TABLES_$*)/robutt_kb.c $< -lcmocka -o $@

$(ENGINE_BIN)/%.asan: tests/engine/%.c $(ENGINE_SRCS) $$(TABLES_$$*)/robutt_kb.c
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(WARN) -O1 -g $(SAN) -Ifirmware/include -I$(TABLES_$*) -Ifirmware/src $(ENGINE_SRCS) $(TABLES_$*)/robutt_kb.c $< -lcmocka -o $@

# The float agreement (the float reference in Python: most of the engine's
# test time) is a suite of its own in make test's second lane: it builds
# only into pytest's temporary folders and times nothing.
TEST_TARGETS += test-agreement
BESIDE_TARGETS += test-agreement

.PHONY: test-engine test-engine-c test-engine-py test-agreement
test-engine: test-engine-c test-engine-py ## engine: stage tests, sanity, sanitizers, bit-exact hashes, guards, map steps (the float agreement: test-agreement)

# The stage tests again with room for 8 classes (the stages base has 2):
# an object of a class the base has not but the runtime could is then
# found after the listing pass by its end[], not at the pass's own test
# (robutt-sim's maxima, 32 classes, bind bases of fewer).
$(ENGINE_BIN)/test_engine_stages_max8: tests/engine/test_engine_stages.c $(ENGINE_SRCS) $(STAGES_GEN)/robutt_kb.c
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(WARN) -O1 -g $(SAN) -DRB_CFG_MAX_CLASSES=8 -Ifirmware/include -I$(STAGES_GEN) -Ifirmware/src $(ENGINE_SRCS) $(STAGES_GEN)/robutt_kb.c $< -lcmocka -o $@

test-engine-c: deps $(addprefix $(ENGINE_BIN)/,$(ENGINE_TESTS)) $(addsuffix .asan,$(addprefix $(ENGINE_BIN)/,$(ENGINE_TESTS))) \
  $(ENGINE_BIN)/test_engine_stages_max8
	@set -e; for t in $(ENGINE_TESTS); do \
	  $(ENGINE_BIN)/$$t; $(ENGINE_BIN)/$$t.asan; done
	$(ENGINE_BIN)/test_engine_stages_max8
	@sh tools/check.sh valgrind-engine-stages valgrind -q --error-exitcode=1 --leak-check=full $(ENGINE_BIN)/test_engine_stages

test-engine-py: venv
	$(PY) -m pytest -q -s -p no:cacheprovider --ignore=tests/engine/test_agreement.py tests/engine

test-agreement: venv ## engine vs the float reference: 100,000 random environments for MARMOT, 40,000 for each other base
	$(PY) -m pytest -q -s -p no:cacheprovider tests/engine/test_agreement.py

# make check's sample: the agreement test on CHECK_AGREE_ENVS random
# environments per base instead of 100,000, and the guard tests; the speed
# copies' exhaustive tests stay in make test.
CHECK_AGREE_ENVS ?= 5000
.PHONY: check-agreement
check-agreement: venv ## engine vs the float reference on a smaller sample (make check)
	RB_AGREE_ENVS=$(CHECK_AGREE_ENVS) $(PY) -m pytest -q -s -p no:cacheprovider \
	  tests/engine/test_agreement.py tests/engine/test_guards.py
