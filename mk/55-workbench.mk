# The workbench (issue 17): the paper's simulator GUI as a web page.
# docs/workbench.md describes the page, its JSON and live mode.
#
#   robutt-sim run SCENARIO.xml --html FILE    robutt-sim replay INPUT... --html FILE
#   robutt-sim serve SCENARIO.xml [--port N]   (127.0.0.1 only)
#
# Two generated headers feed host_sim/hs_wb_*.c:
#   $(HOST_GEN)/robutt_kb_desc.h   the KB as the page sees it (robutt-gen describe)
#   $(WB_GEN)/hs_wb_assets.h       host_sim/workbench/ page, style and script
DEB_PACKAGES += chromium chromium-driver
TEST_TARGETS += test-workbench

WB_SRC := $(sort $(wildcard host_sim/workbench/*))
WB_GEN := $(BUILD)/wb-assets
WB_OUT := $(BUILD)/workbench
HOST_INC += -I$(WB_GEN)

# the stamp runs the tool once per change; the header keeps its mtime when
# its bytes do not change, so nothing recompiles for nothing
$(WB_GEN)/.stamp: $(WB_SRC) host_sim/tools/embed_workbench.py | venv
	@mkdir -p $(@D)
	$(PY) host_sim/tools/embed_workbench.py host_sim/workbench/page.html -o $(WB_GEN)/hs_wb_assets.h
	@touch $@
$(WB_GEN)/hs_wb_assets.h: $(WB_GEN)/.stamp ;

$(HOST_GEN)/.stamp-desc: $(HOST_KB_FILES) | venv
	@mkdir -p $(@D)
	$(PY) -m robutt_gen describe $(KB) -o $(HOST_GEN)/robutt_kb_desc.h
	@touch $@
$(HOST_GEN)/robutt_kb_desc.h: $(HOST_GEN)/.stamp-desc ;

# every host_sim object may include them (the .d files take over once built)
$(patsubst host_sim/%.c,$(HOST_DIR)/sim/%.o,$(wildcard host_sim/hs_wb_*.c)): \
  $(HOST_GEN)/robutt_kb_desc.h $(WB_GEN)/hs_wb_assets.h

.PHONY: test-workbench
# The pages come from the plain build (its figures); live mode's server runs
# the ASan + UBSan build, so that every bad request is also a sanitizer test.
test-workbench: venv ## workbench: the demo page and live mode in headless Chromium (screenshots in build/workbench/)
	@sh tools/ensure-debs.sh chromium chromium-driver
	$(MAKE) --no-print-directory host KB=$(KB)
	$(MAKE) --no-print-directory host KB=$(KB) SANITIZE=1
	@mkdir -p $(WB_OUT)
	ROBUTT_SIM=$(HOST_SIM) ROBUTT_SIM_ASAN=$(HOST_DIR)-asan/robutt-sim ROBUTT_KB=$(KB) ROBUTT_BUILD=$(BUILD) WB_OUT=$(WB_OUT) \
	  $(PY) -m pytest -q -p no:cacheprovider tests/workbench
