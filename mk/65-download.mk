# Knowledge download over CAN (issue 18 part 3): the controller's SDO
# server, the CiA 302-3 objects and the two flash slots, frame by frame
# through the CAN port abstraction on a fake flash that loses power at any
# byte (CMocka, also under ASan + UBSan).
#
# Links the CANopen sources of 40-motion.mk (the frame helpers and
# rb_co_elapsed) and its MARMOT robot table.

# test-download-vcan (the real-SocketCAN run in the QEMU guest) costs
# about 2 minutes of wall time (docs/knowledge-download.md).
TEST_TARGETS += test-download test-download-vcan
BESIDE_TARGETS += test-download-vcan

DL_BUILD := $(BUILD)/download
DL_FW := firmware/src/rb_co_sdo_server.c firmware/src/rb_kb_download.c firmware/src/rb_kb_node.c firmware/src/rb_kb_store.c
DL_TEST_SRC := tests/download/test_download.c tests/download/rig.c tests/download/fake_flash.c tests/canopen/fault_port.c
DL_INC := $(MO_INC) -Itests/download
DL_HDRS := $(MO_HDRS) $(wildcard tests/download/*.h)

.PHONY: test-download test-download-fake test-download-real test-download-boot

$(DL_BUILD)/test_download: $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) $(DL_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(DL_INC) -o $@ $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) -lcmocka -lm
$(DL_BUILD)/test_download_san: $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) $(DL_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_SAN) $(DL_INC) -o $@ $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) -lcmocka -lm

test-download: test-download-fake test-download-real test-download-boot ## knowledge download: SDO server (segmented, block, aborts, timeout), CiA 302-3 objects, two flash slots, a power cut at every KiB (CMocka, + ASan/UBSan); robutt-sim --flash boot slots (pytest)
test-download-fake: $(DL_BUILD)/test_download $(DL_BUILD)/test_download_san
	$(DL_BUILD)/test_download
	$(DL_BUILD)/test_download_san

# The same path with real images and the real bind (rb_kb_binder.c): two
# variants of MARMOT packed by robutt-gen, one with every "fast" rule made
# "slow" (another knowledge base, same robot), one with another centre
# distance (another robot description).
# Two more of another shape (issue 18 part 2): the first rule removed (240
# rules: fits the board's maxima, rb_config.h, which are MARMOT's counts),
# and repeated (242 rules: one above RB_CFG_MAX_RULES).
DL_VARIANTS := $(DL_BUILD)/kb-slow.rbk $(DL_BUILD)/kb-robot2.rbk $(DL_BUILD)/kb-fewer.rbk $(DL_BUILD)/kb-more.rbk
DL_FIRST_RULE := import re, sys; p = sys.argv[2]; s = open(p).read(); \
  r = re.search(r"<rule>.*?</rule>\s*", s, re.S); \
  open(p, "w").write(s[:r.start()] + s[r.end():] if sys.argv[1] == "drop" else s[:r.end()] + r.group(0) + s[r.end():])
DL_IMAGES := $(DL_VARIANTS) $(DL_BUILD)/marmot.rbk
# test-download-vcan's robutt-sim runs marmot.rbk by --kb and is sent
# kb-slow.rbk (another knowledge base, the same robot): MARMOT's own
# timing. On the host's clock the guest had needed a 30 ms period and
# supervision timeouts of 1 to 1.5 s (a stall of the emulated CPU was a
# stall of the bus); on the instruction-count clock (docs/socketcan.md) it
# passes as MARMOT has it.
DL_REAL_FW := $(DL_FW) firmware/src/rb_kb_binder.c firmware/src/rb_kb_image.c $(ENGINE_SRCS) \
  $(GEN)/robutt_kb.c $(GEN)/robutt_robot.c $(GEN)/robutt_kb_image.c $(filter-out $(MO_ROBOT),$(CO_FW))
DL_REAL_SRC := tests/download/test_download_real.c tests/download/rig.c tests/download/fake_flash.c \
  tests/canopen/fault_port.c
DL_REAL_INC := -Ifirmware/include -Ifirmware/src -I$(GEN) -Itests/canopen -Itests/download

$(DL_BUILD)/kb-slow/kb.xml: $(wildcard knowledge/marmot/*.xml) | venv
	@rm -rf $(@D) && mkdir -p $(@D) && cp knowledge/marmot/*.xml $(@D)/
	@sed -i 's#<speed>fast</speed>#<speed>slow</speed>#' $(@D)/rules.xml
$(DL_BUILD)/kb-fewer/kb.xml: $(wildcard knowledge/marmot/*.xml) | venv
	@rm -rf $(@D) && mkdir -p $(@D) && cp knowledge/marmot/*.xml $(@D)/
	@$(PY) -c '$(DL_FIRST_RULE)' drop $(@D)/rules.xml
$(DL_BUILD)/kb-more/kb.xml: $(wildcard knowledge/marmot/*.xml) | venv
	@rm -rf $(@D) && mkdir -p $(@D) && cp knowledge/marmot/*.xml $(@D)/
	@$(PY) -c '$(DL_FIRST_RULE)' repeat $(@D)/rules.xml
$(DL_BUILD)/kb-robot2/kb.xml: $(wildcard knowledge/marmot/*.xml) | venv
	@rm -rf $(@D) && mkdir -p $(@D) && cp knowledge/marmot/*.xml $(@D)/
	@sed -i 's#<centre_distance>200</centre_distance>#<centre_distance>210</centre_distance>#' $(@D)/robot.xml
$(DL_BUILD)/marmot.rbk: $(wildcard knowledge/marmot/*.xml generator/robutt_gen/*.py) | venv
	$(call quiet,PACK,$@)$(PY) -m robutt_gen pack knowledge/marmot -o $@ > /dev/null
$(DL_BUILD)/%.rbk: $(DL_BUILD)/%/kb.xml $(wildcard generator/robutt_gen/*.py)
	$(call quiet,PACK,$@)$(PY) -m robutt_gen pack $(<D) -o $@ > /dev/null

$(DL_BUILD)/test_download_real: $(DL_REAL_SRC) $(DL_REAL_FW) $(DL_HDRS) $(GEN_FILES)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(DL_REAL_INC) -o $@ $(DL_REAL_SRC) $(DL_REAL_FW) -lcmocka -lm
$(DL_BUILD)/test_download_real_san: $(DL_REAL_SRC) $(DL_REAL_FW) $(DL_HDRS) $(GEN_FILES)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_SAN) $(DL_REAL_INC) -o $@ $(DL_REAL_SRC) $(DL_REAL_FW) -lcmocka -lm

# The board's main loop with the download attached (rb_app.c).
DL_APP_SRC := tests/download/test_download_app.c tests/download/rig.c tests/download/fake_flash.c \
  tests/canopen/fault_port.c firmware/app/rb_app.c $(sort $(wildcard firmware/src/*.c)) \
  $(GEN)/robutt_kb.c $(GEN)/robutt_robot.c
$(DL_BUILD)/test_download_app: $(DL_APP_SRC) $(DL_HDRS) $(GEN_FILES) firmware/app/rb_app.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(DL_REAL_INC) -Ifirmware/app -o $@ $(DL_APP_SRC) -lcmocka -lm
$(DL_BUILD)/test_download_app_san: $(DL_APP_SRC) $(DL_HDRS) $(GEN_FILES) firmware/app/rb_app.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_SAN) $(DL_REAL_INC) -Ifirmware/app -o $@ $(DL_APP_SRC) -lcmocka -lm

test-download-real: $(DL_BUILD)/test_download_real $(DL_BUILD)/test_download_real_san $(DL_VARIANTS) \
  $(DL_BUILD)/test_download_app $(DL_BUILD)/test_download_app_san
	$(DL_BUILD)/test_download_real $(DL_VARIANTS)
	$(DL_BUILD)/test_download_real_san $(DL_VARIANTS)
	$(DL_BUILD)/test_download_app $(DL_BUILD)/kb-slow.rbk
	$(DL_BUILD)/test_download_app_san $(DL_BUILD)/kb-slow.rbk

# robutt-sim --flash: which slot boots (pytest on flash files written by
# tests/download/flashfile.py).
DL_HOST_DEP := $(if $(HAVE_HOST),host)
test-download-boot: venv $(DL_HOST_DEP) $(DL_IMAGES)
	$(call quiet,PYTEST,tests/download)ROBUTT_BUILD=$(BUILD) $(PY) -m pytest -q -p no:cacheprovider tests/download

# Real SocketCAN in the QEMU guest (tests/integration/guest/download.sh):
# robutt-gen upload (the canopen package) while robutt-sim drives the
# simulated drives on vcan0. The guest harness of test-socketcan. Three
# block transfers: segmented is tested frame by frame in test-download,
# and in the guest it would take over 60 s (robutt-sim answers one segment
# a control period).
BESIDE_PREP += deps venv $(DL_HOST_DEP) $(DL_IMAGES)
test-download-vcan: deps venv $(DL_HOST_DEP) $(DL_IMAGES) ## knowledge download over vcan0 in a QEMU guest (about 2 min): robutt-gen upload while robutt-sim drives (another KB, a corrupted one, the default; block)
	@BUILD=$(BUILD) PY=$(abspath $(PY)) SUITE=download GUEST_SCRIPT=tests/integration/guest/download.sh \
	  CHECKS=tests/integration/check_download.py VM_MEM=1G sh tests/integration/run-suite.sh
