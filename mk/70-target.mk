# Onboard firmware (issue 7): the STM32F4 image with bxCAN, its size
# figures, flashing with OpenOCD, the Cortex-M0+ helper check of the
# portable core, and the bit-exact comparison host vs Cortex-M4 under QEMU.
# docs/firmware.md explains all of it.

DEB_PACKAGES += gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
TEST_TARGETS += test-target
SIZE_TARGETS += size-firmware
BENCH_TARGETS += bench-target
HAVE_FIRMWARE := 1

FW_DIR := $(BUILD)/firmware
TG_DIR := $(BUILD)/target
# The generated tables. `make generate` (mk/20-generate.mk) writes them for $(KB).
FW_GEN ?= $(BUILD)/gen
FW_GEN_DEP := $(if $(wildcard mk/20-generate.mk),generate)

ARM_CC := arm-none-eabi-gcc
ARM_NM := arm-none-eabi-nm
ARM_OBJCOPY := arm-none-eabi-objcopy
QEMU_ARM := qemu-system-arm
QEMU_FLAGS := -M mps2-an386 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native

FW_WARN := -std=c11 -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic
FW_M4 := -mcpu=cortex-m4 -mthumb -mfloat-abi=soft
FW_M0 := -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft
FW_OPT := -Os -g -ffunction-sections -fdata-sections -fno-common
FW_INC := -Ifirmware/include -Ifirmware/app -I$(FW_GEN)
# The image's runtime configuration (firmware/include/rb_config.h): no rule
# trace. Every target build uses it, so that the tests run what is flashed.
FW_CONFIG := -DRB_CFG_TRACE=0
FW_BOARD_FLAGS ?=
FW_CFLAGS = $(FW_M4) $(FW_OPT) $(FW_WARN) $(FW_INC) -Ifirmware/port/stm32f4 $(FW_CONFIG) \
  $(FW_BOARD_FLAGS) -MMD -MP -fstack-usage -fcallgraph-info=su

# The portable core: everything in firmware/src except the simulated drive.
FW_CORE_SRC := $(filter-out %/rb_drive_sim.c,$(sort $(wildcard firmware/src/*.c)))
FW_APP_SRC := $(sort $(wildcard firmware/app/*.c))
FW_BOARD_SRC := $(sort $(wildcard firmware/port/stm32f4/*.c))
FW_GEN_SRC := $(FW_GEN)/robutt_kb.c $(FW_GEN)/robutt_robot.c

FW_OBJ := $(patsubst firmware/src/%.c,$(FW_DIR)/obj/core/%.o,$(FW_CORE_SRC)) \
  $(patsubst firmware/app/%.c,$(FW_DIR)/obj/app/%.o,$(FW_APP_SRC)) \
  $(patsubst firmware/port/stm32f4/%.c,$(FW_DIR)/obj/board/%.o,$(FW_BOARD_SRC)) \
  $(FW_DIR)/obj/kb/robutt_kb_image.o
# The board binds the knowledge from its image (rb_kb_default_image, main.c):
# the struct tables robutt_kb.c / robutt_robot.c are not linked into it, so
# the runtime has one path. The tests below still link them (FW_GEN_SRC).
FW_ELF := $(FW_DIR)/robutt.elf
FW_LD := firmware/port/stm32f4/stm32f4.ld

.PHONY: firmware firmware-image flash size-firmware test-target bench-target \
  target-unit target-bitrate target-qemu-smoke target-bitexact target-m0plus target-noheap

# The tables first (KB=dir picks the knowledge base), then the image itself.
firmware: $(FW_GEN_DEP) ## build the Cortex-M image build/firmware/robutt.elf/.bin/.hex/.map (KB=dir)
	@$(MAKE) --no-print-directory firmware-image

firmware-image: $(FW_ELF) $(FW_DIR)/robutt.bin $(FW_DIR)/robutt.hex
	@echo "firmware: $(FW_ELF) (kb $(KB)); make size for the figures"

$(FW_DIR)/obj/core/%.o: firmware/src/%.c
	@mkdir -p $(@D)
	$(call quiet,ARM-CC,$@)$(ARM_CC) $(FW_CFLAGS) -c $< -o $@
$(FW_DIR)/obj/app/%.o: firmware/app/%.c
	@mkdir -p $(@D)
	$(call quiet,ARM-CC,$@)$(ARM_CC) $(FW_CFLAGS) -c $< -o $@
$(FW_DIR)/obj/board/%.o: firmware/port/stm32f4/%.c
	@mkdir -p $(@D)
	$(call quiet,ARM-CC,$@)$(ARM_CC) $(FW_CFLAGS) -c $< -o $@
$(FW_DIR)/obj/kb/%.o: $(FW_GEN)/%.c
	@mkdir -p $(@D)
	$(call quiet,ARM-CC,$@)$(ARM_CC) $(FW_CFLAGS) -c $< -o $@

# No C start files (startup.c is ours); newlib-nano only for memcpy/memset.
$(FW_ELF): $(FW_OBJ) $(FW_LD)
	$(call quiet,ARM-LD,$@)$(ARM_CC) $(FW_M4) -nostartfiles --specs=nano.specs -T $(FW_LD) -Wl,--gc-sections \
	  -Wl,-Map=$(FW_DIR)/robutt.map -Wl,--no-warn-rwx-segments -o $@ $(FW_OBJ) -lc -lgcc
$(FW_DIR)/robutt.bin: $(FW_ELF)
	$(call quiet,OBJCOPY,$@)$(ARM_OBJCOPY) -O binary $< $@
$(FW_DIR)/robutt.hex: $(FW_ELF)
	$(call quiet,OBJCOPY,$@)$(ARM_OBJCOPY) -O ihex $< $@

-include $(FW_OBJ:.o=.d)

# ---- Flash ------------------------------------------------------------------
OPENOCD_CMD = openocd -f interface/stlink.cfg -f target/stm32f4x.cfg \
  -c "program $(FW_ELF) verify reset exit"
flash: firmware ## flash with OpenOCD + ST-LINK (prints the command; FLASH_DRY_RUN=1 only prints)
	@echo '$(OPENOCD_CMD)'
ifeq ($(FLASH_DRY_RUN),1)
	@echo "flash: FLASH_DRY_RUN=1, not run"
else
	@sh tools/ensure-debs.sh openocd
	$(OPENOCD_CMD)
endif

# ---- Size figures -------------------------------------------------------------
size-firmware: firmware venv ## flash/RAM of build/firmware/robutt.elf by component + worst stack path
	@$(ARM_CC) $(FW_CFLAGS) -c tests/target/ram_sizes.c -o $(FW_DIR)/ram_sizes.o -MF /dev/null
	@$(PY) tests/target/fw_size.py --map $(FW_DIR)/robutt.map --ci-dir $(FW_DIR)/obj \
	  --sizes-obj $(FW_DIR)/ram_sizes.o --nm $(ARM_NM) --flash-budget 65536 --ram-budget 8192

# ---- Tests ----------------------------------------------------------------------
test-target: target-unit target-bitrate target-qemu-smoke target-bitexact target-noheap target-m0plus ## firmware: unit tests, CAN bit rate from robot.xml, M0+ helper check, no heap, bit-exact host vs Cortex-M4 (QEMU)
	@echo "test-target: all passed"

TG_HOST_CFLAGS := $(FW_WARN) -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all
TG_UNIT := $(TG_DIR)/test_envlink $(TG_DIR)/test_bxcan $(TG_DIR)/test_app

$(TG_DIR)/test_envlink: tests/target/test_envlink.c firmware/src/rb_envlink.c \
  firmware/include/rb_envlink.h firmware/include/rb_engine.h firmware/include/rb_kb_format.h \
  tests/target/fixture/robutt_kb.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)gcc $(TG_HOST_CFLAGS) -Ifirmware/include -Itests/target/fixture -o $@ \
	  tests/target/test_envlink.c firmware/src/rb_envlink.c -lcmocka
$(TG_DIR)/test_bxcan: tests/target/test_bxcan.c firmware/port/stm32f4/bxcan.c \
  firmware/port/stm32f4/bxcan.h firmware/port/stm32f4/stm32f4_regs.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)gcc $(TG_HOST_CFLAGS) -Ifirmware/include -Ifirmware/port/stm32f4 -o $@ \
	  tests/target/test_bxcan.c firmware/port/stm32f4/bxcan.c -lcmocka

# The main loop with the paper MARMOT's tables (its hand-computed values;
# mk/20-generate.mk) and a fake port.
TG_APP_GEN_SRC := $(PAPER_GEN)/robutt_kb.c $(PAPER_GEN)/robutt_robot.c
$(TG_DIR)/test_app: tests/target/test_app.c $(FW_APP_SRC) $(FW_CORE_SRC) $(TG_APP_GEN_SRC) \
  $(wildcard firmware/include/*.h firmware/app/*.h)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)gcc $(TG_HOST_CFLAGS) -Ifirmware/include -Ifirmware/app -I$(PAPER_GEN) -o $@ \
	  tests/target/test_app.c $(FW_APP_SRC) $(FW_CORE_SRC) $(TG_APP_GEN_SRC) -lcmocka

target-unit: deps $(TG_UNIT)
	@for t in $(TG_UNIT); do $$t || exit 1; done

# The board's CAN1 bit rate is robot.xml's; a differing override warns.
target-bitrate: deps venv $(FW_GEN_DEP)
	@ARM_CC=$(ARM_CC) FW_GEN=$(FW_GEN) \
	  FW_CFLAGS_NOBOARD="$(filter-out -MMD -MP -fstack-usage -fcallgraph-info=su -DRB_BOARD_CAN_BITRATE=%,$(FW_CFLAGS))" \
	  $(PY) -m pytest -q -p no:cacheprovider tests/target/test_board_bitrate.py

# QEMU + semihosting harness sanity: a known output and a known exit status.
TG_MPS2 := firmware/port/mps2/startup.c
TG_MPS2_FLAGS := $(FW_M4) -Os -g $(FW_WARN) -ffunction-sections -fdata-sections \
  --specs=nano.specs --specs=rdimon.specs -T firmware/port/mps2/mps2.ld -Wl,--gc-sections \
  -Wl,--no-warn-rwx-segments
$(TG_DIR)/smoke.elf: tests/target/smoke_main.c $(TG_MPS2) firmware/port/mps2/mps2.ld
	@mkdir -p $(@D)
	$(call quiet,ARM-LD,$@)$(ARM_CC) $(TG_MPS2_FLAGS) -o $@ tests/target/smoke_main.c $(TG_MPS2)
target-qemu-smoke: deps $(TG_DIR)/smoke.elf
	@sh tools/check.sh target-qemu-smoke sh tests/target/run_smoke.sh "$(QEMU_ARM) $(QEMU_FLAGS)" $(TG_DIR)/smoke.elf

# Bit-exact: the same vectors through the same engine, host build vs M4 build.
TG_ENGINE_SRC = $(filter firmware/src/rb_engine%.c firmware/src/rb_fuzzify.c \
  firmware/src/rb_program.c firmware/src/rb_defuzz.c firmware/src/rb_kb_image.c,$(FW_CORE_SRC)) \
  $(FW_GEN)/robutt_kb.c $(FW_GEN)/robutt_kb_image.c
# ... and the motion chain after it (kinematics, the safety envelope, the ramp)
TG_MOTION_SRC = tests/target/motion_chain.c firmware/src/rb_envelope.c firmware/src/rb_kin.c \
  firmware/src/rb_trig.c $(FW_GEN)/robutt_robot.c
TG_BX_SRC = tests/target/bitexact_main.c tests/target/vectors.c $(TG_MOTION_SRC)
TG_BX_INC = -Ifirmware/include -I$(FW_GEN) -Itests/target

target-bitexact: deps $(FW_GEN_DEP)
	@$(MAKE) --no-print-directory $(TG_DIR)/bitexact-host $(TG_DIR)/bitexact-m4.elf
	@sh tools/check.sh target-bitexact sh tests/target/run_bitexact.sh "$(QEMU_ARM) $(QEMU_FLAGS)" $(TG_DIR) 10000

$(TG_DIR)/bitexact-host: $(TG_BX_SRC) $(TG_ENGINE_SRC) tests/target/vectors.h tests/target/motion_chain.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)gcc $(FW_WARN) -O2 -fsanitize=address,undefined -fno-sanitize-recover=all $(TG_BX_INC) \
	  -o $@ $(TG_BX_SRC) $(TG_ENGINE_SRC)
$(TG_DIR)/bitexact-m4.elf: $(TG_BX_SRC) $(TG_ENGINE_SRC) tests/target/vectors.h tests/target/motion_chain.h $(TG_MPS2)
	@mkdir -p $(@D)
	$(call quiet,ARM-LD,$@)$(ARM_CC) $(TG_MPS2_FLAGS) $(FW_CONFIG) $(TG_BX_INC) -DBX_BOUND_IMAGE=1 -o $@ $(TG_BX_SRC) \
	  $(TG_ENGINE_SRC) $(TG_MPS2)

# Cortex-M0+: the portable core must not need float or 64-bit division helpers.
TG_M0_SRC = $(FW_CORE_SRC) $(FW_APP_SRC) $(FW_GEN_SRC)
target-m0plus: deps $(FW_GEN_DEP)
	@rm -rf $(TG_DIR)/m0plus && mkdir -p $(TG_DIR)/m0plus
	@for f in $(TG_M0_SRC); do \
	  $(ARM_CC) $(FW_M0) $(FW_OPT) $(FW_WARN) $(FW_INC) $(FW_CONFIG) -c $$f \
	    -o $(TG_DIR)/m0plus/$$(basename $$f .c).o || exit 1; done
	@sh tools/check.sh target-m0plus-helpers sh tests/target/check_helpers.sh $(ARM_NM) $(TG_DIR)/m0plus/*.o
	@$(ARM_CC) $(FW_M0) $(FW_OPT) $(FW_WARN) -c tests/target/canary_helpers.c -o $(TG_DIR)/canary.o
	@if sh tests/target/check_helpers.sh $(ARM_NM) $(TG_DIR)/canary.o 2>/dev/null; then \
	  echo "tests/target/check_helpers.sh:1: error: the check let the canary's helpers through" >&2; exit 1; \
	else echo "check passed: target-m0plus-canary (the check rejects float and 64-bit division)"; fi

# No heap in the image: nothing of malloc & co may be linked in.
target-noheap: firmware
	@sh tools/check.sh target-noheap sh tests/target/check_noheap.sh $(ARM_NM) $(FW_ELF)

# ---- Figures: instructions per step on the Cortex-M4 (QEMU trace count) ------
$(TG_DIR)/icount-m4.elf: tests/target/icount_main.c tests/target/vectors.c $(TG_ENGINE_SRC) $(TG_MOTION_SRC) \
  tests/target/motion_chain.h $(TG_MPS2)
	@mkdir -p $(@D)
	$(call quiet,ARM-LD,$@)$(ARM_CC) $(TG_MPS2_FLAGS) $(FW_CONFIG) $(TG_BX_INC) -o $@ tests/target/icount_main.c \
	  tests/target/vectors.c $(TG_ENGINE_SRC) $(TG_MOTION_SRC) $(TG_MPS2)
# The same on the compiled-in struct tables (ICOUNT_COMPILED_IN): the step
# before knowledge images, for the 2 % comparison of issue 18.
$(TG_DIR)/icount-m4-compiled.elf: tests/target/icount_main.c tests/target/vectors.c $(TG_ENGINE_SRC) $(TG_MOTION_SRC) \
  tests/target/motion_chain.h $(TG_MPS2)
	@mkdir -p $(@D)
	$(call quiet,ARM-LD,$@)$(ARM_CC) $(TG_MPS2_FLAGS) $(FW_CONFIG) $(TG_BX_INC) -DICOUNT_COMPILED_IN=1 -o $@ \
	  tests/target/icount_main.c tests/target/vectors.c $(TG_ENGINE_SRC) $(TG_MOTION_SRC) $(TG_MPS2)
bench-target: deps venv $(FW_GEN_DEP) ## figures (the headline): instructions per inference step on the Cortex-M4 (QEMU), time at 168 MHz, the image's flash and RAM
	@$(MAKE) --no-print-directory $(TG_DIR)/icount-m4.elf firmware-image
	@$(PY) tests/target/icount.py --qemu "$(QEMU_ARM) $(QEMU_FLAGS)" --elf $(TG_DIR)/icount-m4.elf \
	  --log $(TG_DIR)/icount.log --map $(FW_DIR)/robutt.map
.PHONY: bench-target-compiled-in
bench-target-compiled-in: deps venv $(FW_GEN_DEP) ## figures: bench-target on the compiled-in struct tables (the step before knowledge images)
	@$(MAKE) --no-print-directory $(TG_DIR)/icount-m4-compiled.elf
	@$(PY) tests/target/icount.py --qemu "$(QEMU_ARM) $(QEMU_FLAGS)" --elf $(TG_DIR)/icount-m4-compiled.elf \
	  --log $(TG_DIR)/icount-compiled.log
