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
