# The safety envelope (issue 15, firmware/src/rb_envelope.c): CMocka unit
# tests with hand-computed caps, plain and under ASan + UBSan, and the
# property test: thousands of random dense fields run by robutt-sim with
# the envelope on, none of them with a contact (tests/envelope/).
#
# The unit tests are built against the paper MARMOT's tables, $(PAPER_GEN)
# (mk/20-generate.mk: their hand-computed numbers are its, whatever KB=
# says).

DEB_PACKAGES += gcc libcmocka-dev
TEST_TARGETS += test-envelope

EV_BUILD := $(BUILD)/envelope
EV_GEN := $(PAPER_GEN)
EV_CFLAGS := -std=c11 -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic -O1 -g
EV_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
EV_INC := -Ifirmware/include -I$(EV_GEN)
EV_FW := firmware/src/rb_envelope.c firmware/src/rb_kin.c firmware/src/rb_trig.c
EV_SRC := tests/envelope/test_envelope.c $(EV_FW) $(EV_GEN)/robutt_robot.c
EV_HDRS := $(wildcard firmware/include/*.h)
# the property test's fields and runs (override for a longer run)
EV_FIELDS ?= 3000

.PHONY: test-envelope test-envelope-unit

$(EV_BUILD)/test_envelope: $(EV_SRC) $(EV_HDRS) $(EV_GEN)/robutt_kb.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(EV_CFLAGS) $(EV_INC) -o $@ $(EV_SRC) -lcmocka -lm
$(EV_BUILD)/test_envelope_san: $(EV_SRC) $(EV_HDRS) $(EV_GEN)/robutt_kb.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(EV_CFLAGS) $(EV_SAN) $(EV_INC) -o $@ $(EV_SRC) -lcmocka -lm

test-envelope-unit: $(EV_BUILD)/test_envelope $(EV_BUILD)/test_envelope_san
	$(EV_BUILD)/test_envelope
	$(EV_BUILD)/test_envelope_san

test-envelope: test-envelope-unit host ## safety envelope: hand-computed caps (CMocka, + ASan/UBSan), no contact in EV_FIELDS random dense fields
	ROBUTT_SIM=$(HOST_SIM) EV_FIELDS=$(EV_FIELDS) $(PY) -m pytest -q -s -p no:cacheprovider tests/envelope
