# Knowledge download over CAN (issue 18 part 3): the controller's SDO
# server, the CiA 302-3 objects and the two flash slots, frame by frame
# through the CAN port abstraction on a fake flash that loses power at any
# byte (CMocka, also under ASan + UBSan).
#
# Links the CANopen sources of 40-motion.mk (the frame helpers and
# rb_co_elapsed) and its MARMOT robot table.

TEST_TARGETS += test-download

DL_BUILD := $(BUILD)/download
DL_FW := firmware/src/rb_co_sdo_server.c firmware/src/rb_kb_download.c firmware/src/rb_kb_store.c
DL_TEST_SRC := tests/download/test_download.c tests/download/fake_flash.c tests/canopen/fault_port.c
DL_INC := $(MO_INC) -Itests/download
DL_HDRS := $(MO_HDRS) $(wildcard tests/download/*.h)

.PHONY: test-download

$(DL_BUILD)/test_download: $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) $(DL_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(DL_INC) -o $@ $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) -lcmocka -lm
$(DL_BUILD)/test_download_san: $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) $(DL_HDRS)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(MO_CC) $(MO_CFLAGS) $(MO_SAN) $(DL_INC) -o $@ $(DL_TEST_SRC) $(DL_FW) $(CO_FW) $(MO_ROBOT) -lcmocka -lm

test-download: $(DL_BUILD)/test_download $(DL_BUILD)/test_download_san ## knowledge download: SDO server (segmented, block, aborts, timeout), CiA 302-3 objects, two flash slots, a power cut at every KiB (CMocka, + ASan/UBSan)
	$(DL_BUILD)/test_download
	$(DL_BUILD)/test_download_san
