# Motion (rb_kin, rb_trig) and the CANopen master (rb_co_*, rb_drive_sim)
# of issue 4: CMocka suites, each also under ASan + UBSan, and the pytest
# files of the robot description (generator/robutt_gen/robot.py, dbc.py).
#
# The C suites link a robutt_robot.c rendered from knowledge/marmot (always
# MARMOT: the tests hand-compute its numbers) by tests/motion/render_robot.py
# into build/motion/gen/, so they do not depend on the full KB compiler.

DEB_PACKAGES += gcc libcmocka-dev
TEST_TARGETS += test-motion test-canopen

MO_BUILD := $(BUILD)/motion
CO_BUILD := $(BUILD)/canopen
MO_GEN := $(MO_BUILD)/gen
MO_CC ?= gcc
MO_CFLAGS := -std=c11 -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic -O1 -g
MO_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
MO_INC := -Ifirmware/include -Ifirmware/src -I$(MO_GEN) -Itests/canopen
MO_ROBOT := $(MO_GEN)/robutt_robot.c

MO_FW := firmware/src/rb_trig.c firmware/src/rb_kin.c
CO_FW := $(MO_FW) firmware/src/rb_co_master.c firmware/src/rb_co_sdo.c \
         firmware/src/rb_co_frames.c firmware/src/rb_drive_sim.c
MO_HDRS := $(wildcard firmware/include/*.h firmware/src/*.h tests/canopen/*.h)
MO_TEST_SRC := tests/motion/test_kin.c
CO_TEST_SRC := tests/canopen/test_canopen.c tests/canopen/bench.c tests/canopen/fault_port.c

.PHONY: test-motion test-canopen test-motion-py

$(MO_GEN)/.stamp: knowledge/marmot/robot.xml knowledge/schema/robot.xsd generator/robutt_gen/robot.py \
                  $(wildcard generator/robutt_gen/templates/robot.*.j2) tests/motion/render_robot.py | venv
	@mkdir -p $(MO_GEN)
	$(call quiet,GEN,$(MO_GEN))$(PY) tests/motion/render_robot.py knowledge/marmot $(MO_GEN)
	@touch $@
$(MO_ROBOT): $(MO_GEN)/.stamp ;

$(MO_BUILD)/test_kin: $(MO_TEST_SRC) $(MO_FW) $(MO_ROBOT) $(MO_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_INC) -o $@ $(MO_TEST_SRC) $(MO_FW) $(MO_ROBOT) -lcmocka -lm
$(MO_BUILD)/test_kin_san: $(MO_TEST_SRC) $(MO_FW) $(MO_ROBOT) $(MO_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_SAN) $(MO_INC) -o $@ $(MO_TEST_SRC) $(MO_FW) $(MO_ROBOT) -lcmocka -lm
$(CO_BUILD)/test_canopen: $(CO_TEST_SRC) $(CO_FW) $(MO_ROBOT) $(MO_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_INC) -o $@ $(CO_TEST_SRC) $(CO_FW) $(MO_ROBOT) -lcmocka -lm
$(CO_BUILD)/test_canopen_san: $(CO_TEST_SRC) $(CO_FW) $(MO_ROBOT) $(MO_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_SAN) $(MO_INC) -o $@ $(CO_TEST_SRC) $(CO_FW) $(MO_ROBOT) -lcmocka -lm

test-motion: $(MO_BUILD)/test_kin $(MO_BUILD)/test_kin_san test-motion-py ## kinematics, trig, ramps (CMocka, + ASan/UBSan) and robot.xml/DBC pytest
	$(MO_BUILD)/test_kin
	$(MO_BUILD)/test_kin_san

test-canopen: $(CO_BUILD)/test_canopen $(CO_BUILD)/test_canopen_san ## CANopen master vs. simulated drives, every fault injected (CMocka, + ASan/UBSan)
	$(CO_BUILD)/test_canopen
	$(CO_BUILD)/test_canopen_san

test-motion-py: venv
	$(PY) -m pytest -q -p no:cacheprovider tests/motion tests/canopen
