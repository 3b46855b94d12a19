# Reliability (issue 9): libFuzzer harnesses, fault-injection scenarios,
# generator property tests, the bad-input catalogue, static analysis and a
# valgrind pass over robutt-sim. docs/safety.md and docs/errors.md hold
# the figures and the catalogue.
#
#   make fuzz FUZZ_SECONDS=N     every harness N seconds (default 60)
#   make fuzz-<harness>          one harness (env scenario canlog envlink engine master closedloop livebody kbbind sdoserver)
#   make test-fuzz               the short run of `make test`: FUZZ_CI_SECONDS (15) each
#   long run (documented in docs/safety.md):
#     make fuzz FUZZ_SECONDS=3600 FUZZ_JOBS=2

DEB_PACKAGES += clang-14 libclang-rt-14-dev cppcheck clang-tidy valgrind libexpat1-dev libcmocka-dev
TEST_TARGETS += test-fuzz test-faults test-property test-errors lint test-valgrind
# beside the other suites in make test (Makefile): the fuzzers build into
# build/fuzz, the property tests into temporary folders, lint reads; their
# shared inputs (the generated code, the workbench's assets) come first
BESIDE_TARGETS += test-fuzz test-property lint
BESIDE_PREP += fuzz-build $(GEN_FILES)
CHECK_TARGETS += test-errors

RL_DIR := $(BUILD)/reliability
FZ_DIR := $(BUILD)/fuzz
FZ_CC := clang-14
FZ_FLAGS := -std=c11 -D_DEFAULT_SOURCE -g -O1 -fno-omit-frame-pointer \
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -Wall -Wextra -Wshadow -pedantic -Werror
FUZZ_SECONDS ?= 60
FUZZ_CI_SECONDS ?= 15
FUZZ_JOBS ?= 1
FZ_HARNESSES := env scenario canlog envlink engine master closedloop livebody kbbind sdoserver

FZ_HOST_INC := -Ihost_sim -Ifirmware/include -Itests/fuzz
FZ_CORE_INC := -Ifirmware/include -Ifirmware/src -I$(GEN) -Itests/fuzz -Itests/canopen
FZ_SRC_env := host_sim/hs_env.c host_sim/hs_diag.c host_sim/hs_files.c host_sim/hs_xmlraw.c
FZ_SRC_scenario := host_sim/hs_scenario.c host_sim/hs_env.c host_sim/hs_diag.c host_sim/hs_files.c host_sim/hs_xmlraw.c
FZ_SRC_canlog := host_sim/hs_canlog.c host_sim/hs_diag.c host_sim/hs_files.c
FZ_SRC_envlink := firmware/src/rb_envlink.c
FZ_SRC_engine := firmware/src/rb_engine.c firmware/src/rb_fuzzify.c firmware/src/rb_program.c \
  firmware/src/rb_defuzz.c $(GEN)/robutt_kb.c
# kbbind (issue 18): rb_kb_bind on any bytes, then the engine on what bound
FZ_SRC_kbbind := firmware/src/rb_kb_image.c $(FZ_SRC_engine)
# with robutt-sim's maxima (mk/50-host.mk): images of other shapes bind
# and the engine runs them, as in robutt-sim --kb
FZ_INC_kbbind := $(FZ_CORE_INC) $(HOST_MAXIMA)
# sdoserver (issue 18 part 3): the SDO server, the 302-3 objects and the slots on a fake flash
FZ_SRC_sdoserver := firmware/src/rb_co_sdo_server.c firmware/src/rb_kb_download.c firmware/src/rb_kb_store.c \
  firmware/src/rb_co_frames.c firmware/src/rb_co_master.c firmware/src/rb_co_sdo.c tests/download/fake_flash.c \
  $(GEN)/robutt_robot.c
FZ_INC_sdoserver := $(FZ_CORE_INC) -Itests/download
FZ_SRC_master := firmware/src/rb_trig.c firmware/src/rb_kin.c firmware/src/rb_co_master.c \
  firmware/src/rb_co_sdo.c firmware/src/rb_co_frames.c firmware/src/rb_drive_sim.c \
  tests/canopen/bench.c tests/canopen/fault_port.c $(GEN)/robutt_robot.c
# closedloop (issue 21): robutt-sim's run and replay with two inputs at once
# (scenario or recording + --can-in), time jumps and devices: all of host_sim
# but main.c, the firmware core and the generated tables
FZ_SRC_closedloop := $(filter-out host_sim/main.c,$(sort $(wildcard host_sim/*.c))) \
  $(sort $(wildcard firmware/src/*.c)) $(GEN)/robutt_kb_image.c
FZ_INC_closedloop := -Ihost_sim -I$(GEN) -I$(WB_GEN) -Ifirmware/include -Itests/fuzz -DRB_CFG_TRACE=1
FZ_LIBS_closedloop := -lexpat -lm
FZ_SRC_livebody := host_sim/hs_wb_body.c host_sim/hs_world.c host_sim/hs_scenario.c host_sim/hs_env.c \
  host_sim/hs_diag.c host_sim/hs_files.c host_sim/hs_xmlraw.c
FZ_INC_livebody := $(FZ_HOST_INC)
FZ_LIBS_livebody := -lexpat -lm
FZ_INC_env := $(FZ_HOST_INC)
FZ_INC_scenario := $(FZ_HOST_INC)
FZ_INC_canlog := $(FZ_HOST_INC)
FZ_INC_envlink := $(FZ_CORE_INC)
FZ_INC_engine := $(FZ_CORE_INC)
FZ_INC_master := $(FZ_CORE_INC)
FZ_LIBS_env := -lexpat -lm
FZ_LIBS_scenario := -lexpat -lm
FZ_HDRS := $(wildcard firmware/include/*.h firmware/src/*.h host_sim/*.h tests/fuzz/*.h tests/canopen/*.h)

define FZ_RULE
$(FZ_DIR)/fuzz_$(1): tests/fuzz/fuzz_$(1).c $(FZ_SRC_$(1)) $(FZ_HDRS) | deps
	@mkdir -p $(FZ_DIR)
	$$(call quiet,CCLD,$$@)$(FZ_CC) $(FZ_FLAGS) $(FZ_INC_$(1)) -o $$@ tests/fuzz/fuzz_$(1).c $(FZ_SRC_$(1)) $(FZ_LIBS_$(1))

.PHONY: fuzz-$(1)
fuzz-$(1): $(FZ_DIR)/fuzz_$(1) ## (one libFuzzer harness, FUZZ_SECONDS=N)
	@sh tests/fuzz/run.sh $(FZ_DIR) $(1) $(FUZZ_SECONDS) $(FUZZ_JOBS)
endef
$(foreach h,$(FZ_HARNESSES),$(eval $(call FZ_RULE,$(h))))

$(FZ_DIR)/fuzz_engine $(FZ_DIR)/fuzz_envlink $(FZ_DIR)/fuzz_master $(FZ_DIR)/fuzz_closedloop $(FZ_DIR)/fuzz_kbbind: $(GEN_FILES)
# kbbind's best seed is the default base's own image (mode byte 0 and 1:
# the CRC as it is, and recomputed), made from the build, not committed
$(FZ_DIR)/fuzz_kbbind: $(FZ_DIR)/work/kbbind/default-image
$(FZ_DIR)/work/kbbind/default-image: $(GEN_STAMP)
	@mkdir -p $(@D)
	@$(GEN_TOOL) pack $(KB) -o $(@D)/.default.rbk >/dev/null
	@printf '\000' | cat - $(@D)/.default.rbk > $@
	@printf '\001' | cat - $(@D)/.default.rbk > $(@D)/default-image-crc
	@$(GEN_TOOL) pack $(PAPER_KB) -o $(@D)/.paper.rbk >/dev/null
	@printf '\000' | cat - $(@D)/.paper.rbk > $(@D)/paper-image
	@rm -f $(@D)/.default.rbk $(@D)/.paper.rbk
# closedloop links all of host_sim, the workbench's recorder too: its two
# generated headers (mk/55-workbench.mk)
$(FZ_DIR)/fuzz_closedloop: $(WB_GEN)/hs_wb_assets.h $(GEN)/robutt_kb_desc.h

.PHONY: fuzz fuzz-build test-fuzz
fuzz-build: $(addprefix $(FZ_DIR)/fuzz_,$(FZ_HARNESSES))

fuzz: fuzz-build ## run every libFuzzer harness FUZZ_SECONDS each (default 60); figures in build/fuzz/summary.txt
	@rm -f $(FZ_DIR)/summary.txt
	@set -e; for h in $(FZ_HARNESSES); do sh tests/fuzz/run.sh $(FZ_DIR) $$h $(FUZZ_SECONDS) $(FUZZ_JOBS); done
	@cat $(FZ_DIR)/summary.txt

test-fuzz: fuzz-build ## short fuzz run of every harness (FUZZ_CI_SECONDS, 15 s each) + seed corpus replay
	@rm -f $(FZ_DIR)/summary.txt
	@set -e; for h in $(FZ_HARNESSES); do sh tools/check.sh fuzz-$$h sh tests/fuzz/run.sh $(FZ_DIR) $$h $(FUZZ_CI_SECONDS) 1; done
	@cat $(FZ_DIR)/summary.txt

# ---- fault injection: the firmware main loop (rb_app) with the master,
# three simulated drives, the perception link, on the fault-injecting port;
# CMocka, plain and under ASan + UBSan; then robutt-sim end to end (pytest).
FT_SRC := tests/faults/test_faults.c tests/faults/app_bench.c tests/canopen/fault_port.c firmware/app/rb_app.c \
  $(filter-out firmware/src/rb_drive_sim.c,$(sort $(wildcard firmware/src/*.c))) firmware/src/rb_drive_sim.c \
  $(GEN)/robutt_kb.c $(GEN)/robutt_robot.c
FT_CFLAGS := -std=c11 -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic -g -O1 \
  -Ifirmware/include -Ifirmware/src -Ifirmware/app -I$(GEN) -Itests/canopen -Itests/faults
FT_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer

$(RL_DIR)/test_faults: $(FT_SRC) $(FZ_HDRS) $(wildcard tests/faults/*.h firmware/app/*.h) $(GEN_FILES)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(FT_CFLAGS) -o $@ $(FT_SRC) -lcmocka
$(RL_DIR)/test_faults_san: $(FT_SRC) $(FZ_HDRS) $(wildcard tests/faults/*.h firmware/app/*.h) $(GEN_FILES)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(FT_CFLAGS) $(FT_SAN) -o $@ $(FT_SRC) -lcmocka

.PHONY: test-faults test-property test-errors test-valgrind lint lint-cppcheck lint-clang-tidy
test-faults: deps venv $(RL_DIR)/test_faults $(RL_DIR)/test_faults_san ## fault injection end to end: every fault, frames after it, periods to a stop
	$(RL_DIR)/test_faults
	$(RL_DIR)/test_faults_san
	$(MAKE) --no-print-directory host SANITIZE=1
	ROBUTT_SIM=$(BUILD)/host-asan/robutt-sim $(PY) -m pytest -q -p no:cacheprovider tests/faults

# ---- generator property tests (hypothesis): random valid KBs agree with
# the float reference, random invalid ones fail cleanly.
PROPERTY_EXAMPLES ?= 60
test-property: venv ## hypothesis: random KBs compiled + run agree with the float reference; invalid ones give file:line errors
	ROBUTT_BUILD=$(BUILD) ROBUTT_PROPERTY_EXAMPLES=$(PROPERTY_EXAMPLES) \
	  $(PY) -m pytest -q -p no:cacheprovider tests/property

# ---- the bad-input catalogue (docs/errors.md) against the real tools.
test-errors: venv ## docs/errors.md against the tools' output on bad inputs and against the sources' messages, both ways
	$(MAKE) --no-print-directory host SANITIZE=1
	ROBUTT_SIM=$(BUILD)/host-asan/robutt-sim ROBUTT_BUILD=$(BUILD) \
	  $(PY) -m pytest -q -p no:cacheprovider tests/errors

# ---- valgrind memcheck over robutt-sim (the plain build: valgrind and
# ASan do not mix) replaying a few files, good and bad.
VG_INPUTS := tests/host_sim/replay/table1.xml tests/host_sim/replay/crowded.xml \
  tests/host_sim/corpus/env/recording_mixed.xml tests/host_sim/corpus/env/nan_value.xml \
  tests/host_sim/corpus/env/doctype.xml
test-valgrind: deps host ## valgrind memcheck: robutt-sim replay of good and bad files, and one short run
	@mkdir -p $(RL_DIR)
	valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
	  $(HOST_SIM) replay $(VG_INPUTS) --out $(RL_DIR)/vg-out --can-log $(RL_DIR)/vg-can.log; \
	  rc=$$?; test $$rc -eq 2 || { echo "mk/90-reliability.mk: error: valgrind replay exit $$rc (want 2: bad inputs present)" >&2; exit 1; }
	valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
	  $(HOST_SIM) run tests/host_sim/golden/short.xml --quiet --result $(RL_DIR)/vg-result.json >/dev/null; \
	  rc=$$?; test $$rc -eq 0 -o $$rc -eq 4 || { echo "mk/90-reliability.mk: error: valgrind run exit $$rc (0 reached, 4 timeout)" >&2; exit 1; }
	@echo "check passed: test-valgrind (memcheck clean: replay and run)"

# ---- static analysis of firmware/ (configuration: .cppcheck, .clang-tidy)
LINT_SRC := $(sort $(wildcard firmware/src/*.c firmware/app/*.c firmware/port/stm32f4/*.c))
LINT_INC := -Ifirmware/include -Ifirmware/src -Ifirmware/app -Ifirmware/port/stm32f4 -I$(GEN) -DRB_CFG_TRACE=0
# Known clang-tidy findings, one `file:line:check` each, filtered out of the
# run; anything else fails. Each is reported to the file's owner:
#  - rb_kin.c:370 32-bit product widened after the multiply; bounded by the
#    comment above it (rate < 2^24, dt <= 2000 ms), so no loss today
TIDY_KNOWN := firmware/src/rb_kin.c:370:bugprone-misplaced-widening-cast

lint: lint-cppcheck lint-clang-tidy ## cppcheck + clang-tidy on firmware/, clean (config .cppcheck, .clang-tidy)

lint-cppcheck: deps $(GEN_FILES)
	@mkdir -p $(RL_DIR)/cppcheck
	cppcheck --project=.cppcheck --enable=warning,style,performance,portability --inline-suppr \
	  --error-exitcode=1 --std=c11 -q --template='{file}:{line}: error: {message} [{id}]'
	@echo "check passed: lint-cppcheck ($(words $(LINT_SRC)) files clean)"

lint-clang-tidy: deps $(GEN_FILES)
	@mkdir -p $(RL_DIR)
	@rm -f $(RL_DIR)/clang-tidy.txt
	@for f in $(LINT_SRC); do \
	  clang-tidy-14 --quiet $$f -- -std=c11 $(LINT_INC) 2>/dev/null | grep -E ': (warning|error): ' \
	    >> $(RL_DIR)/clang-tidy.txt; done; true
	@sed -E 's#^$(CURDIR)/##; s#^([^:]+):([0-9]+):[0-9]+: (warning|error): .*\[([^],]+).*#\1:\2:\4 &#' \
	  $(RL_DIR)/clang-tidy.txt | awk -v known="$(TIDY_KNOWN)" \
	  'BEGIN { n = split(known, k, " "); for (i = 1; i <= n; i++) skip[k[i]] = 1 } \
	   !($$1 in skip) { $$1 = ""; sub(/^ /, ""); print; bad++ } END { exit bad > 0 }' >&2 \
	  || { echo "mk/90-reliability.mk: error: clang-tidy found new issues in firmware/ (above)" >&2; exit 1; }
	@echo "check passed: lint-clang-tidy ($(words $(LINT_SRC)) files, $(words $(TIDY_KNOWN)) known findings reported)"
