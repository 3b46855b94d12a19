# Knowledge compiler: KB=dir -> $(GEN)/robutt_kb.{h,c}, robutt_kb_image.c (the packed
# image, docs/knowledge-image.md) and robutt_robot.{h,c}.
# The stamp's name carries the KB path, so switching KB regenerates; the
# writer keeps unchanged files' mtimes, so C objects rebuild only on change.

GEN ?= $(BUILD)/gen
GEN_TOOL := $(VENV)/bin/robutt-gen
GEN_INPUTS := $(wildcard generator/robutt_gen/*.py generator/robutt_gen/templates/*.j2 knowledge/schema/*.xsd)
GEN_STAMP := $(GEN)/.stamp$(subst /,_,$(abspath $(KB)))
GEN_FILES := $(GEN)/robutt_kb.h $(GEN)/robutt_kb.c $(GEN)/robutt_kb_image.c $(GEN)/robutt_robot.h $(GEN)/robutt_robot.c

.PHONY: generate
generate: $(GEN_STAMP) ## compile KB (default knowledge/marmot) into build/gen/ with a report
	@$(GEN_TOOL) build $(KB) -o $(GEN) --report | sed -n '1,3p;/output error bound/,$$p'

$(GEN_STAMP): $(wildcard $(KB)/*.xml) $(GEN_INPUTS) $(VENV)/.installed
	@mkdir -p $(GEN)
	@rm -f $(GEN)/.stamp*
	$(call quiet,GEN,$(GEN))$(GEN_TOOL) build $(KB) -o $(GEN)
	@touch $@

$(GEN_FILES): $(GEN_STAMP) ;

# The paper's MARMOT (knowledge/marmot_paper: reach_target and
# avoid_obstacles, Tables II / III), the default until issue 15's
# redesign. The suites whose hand-computed values, pinned figures and
# hand-checked CAN logs were made with it build against it here, whatever
# KB= says: they test the engine, the ports and the protocol, not the
# default's navigation (which the scenario, sweep and agreement suites do).
PAPER_KB := knowledge/marmot_paper
PAPER_GEN := $(BUILD)/gen-paper
PAPER_FILES := $(PAPER_GEN)/robutt_kb.h $(PAPER_GEN)/robutt_kb.c $(PAPER_GEN)/robutt_kb_image.c \
  $(PAPER_GEN)/robutt_robot.h $(PAPER_GEN)/robutt_robot.c

$(PAPER_GEN)/.stamp: $(wildcard $(PAPER_KB)/*.xml) $(GEN_INPUTS) $(VENV)/.installed
	@mkdir -p $(PAPER_GEN)
	$(call quiet,GEN,$(PAPER_GEN))$(GEN_TOOL) build $(PAPER_KB) -o $(PAPER_GEN)
	@touch $@

$(PAPER_FILES): $(PAPER_GEN)/.stamp ;
