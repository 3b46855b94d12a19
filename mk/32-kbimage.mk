# Knowledge images (issue 18, parts 1 and 2; docs/knowledge-image.md):
# rb_kb_bind's CMocka tests on the paper MARMOT's image against its
# compiled-in tables (plain, then under ASan + UBSan), and the pytest
# suite: robutt-gen pack's determinism and errors, and outputs bit for bit
# the same through a bound image as through the compiled-in tables on
# several bases; robutt-sim --kb. The libFuzzer harness is fuzz_kbbind
# (mk/90-reliability.mk).

DEB_PACKAGES += gcc libcmocka-dev
TEST_TARGETS += test-kbimage
CHECK_TARGETS += test-kbimage-c

KI_BUILD := $(BUILD)/kbimage
KI_CFLAGS := -std=c11 -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic -O1 -g
KI_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
KI_INC := -Ifirmware/include -Ifirmware/src -I$(PAPER_GEN)
KI_SRC := tests/kbimage/test_kb_image.c firmware/src/rb_kb_image.c $(ENGINE_SRCS) \
  $(PAPER_GEN)/robutt_kb.c $(PAPER_GEN)/robutt_robot.c $(PAPER_GEN)/robutt_kb_image.c
KI_HDRS := $(wildcard firmware/include/*.h firmware/src/*.h)

$(KI_BUILD)/test_kb_image: $(KI_SRC) $(KI_HDRS) $(PAPER_FILES)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(KI_CFLAGS) $(KI_INC) -o $@ $(KI_SRC) -lcmocka
$(KI_BUILD)/test_kb_image_san: $(KI_SRC) $(KI_HDRS) $(PAPER_FILES)
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(KI_CFLAGS) $(KI_SAN) $(KI_INC) -o $@ $(KI_SRC) -lcmocka

.PHONY: test-kbimage test-kbimage-c
test-kbimage-c: deps $(KI_BUILD)/test_kb_image $(KI_BUILD)/test_kb_image_san ## rb_kb_bind's CMocka tests alone, plain and ASan+UBSan (make check)
	$(KI_BUILD)/test_kb_image
	$(KI_BUILD)/test_kb_image_san

# robutt-sim --kb (tests/kbimage/test_sim_kb.py) runs the plain build; one
# test also builds a robutt-sim for a retuned base (make host KB=...) to
# compare with --kb.
test-kbimage: test-kbimage-c venv host ## knowledge images: rb_kb_bind refusals (CMocka, + ASan/UBSan), pack determinism, bit-exact bound vs compiled-in on six bases, robutt-sim --kb
	$(call quiet,PYTEST,tests/kbimage)ROBUTT_SIM=$(HOST_SIM) $(PY) -m pytest -q -p no:cacheprovider tests/kbimage
