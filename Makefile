# Robutt - fuzzy behaviour controller for holonomic robots.
# `make help` lists the targets. Each part of the project adds its rules in
# mk/NN-part.mk; the numeric prefix fixes the include order.

KB ?= knowledge/marmot
BUILD ?= build
OUT ?= out
VENV ?= .venv
PY := $(VENV)/bin/python

.DEFAULT_GOAL := help
.DELETE_ON_ERROR:

# Fragments append to these.
DEB_PACKAGES :=
TEST_TARGETS :=
BENCH_TARGETS :=
SIZE_TARGETS :=
CLEAN_DIRS := $(BUILD) $(OUT)

include $(sort $(wildcard mk/*.mk))

.PHONY: help test bench size clean

help: ## list the targets
	@echo "Robutt make targets (KB=$(KB)):"
	@# first description wins: a part's own beats mk/99-missing.mk's placeholder
	@grep -hE '^[a-zA-Z0-9_.-]+:.*## ' $(MAKEFILE_LIST) | \
	  awk -F':.*## ' '!seen[$$1]++ { printf "  %-18s %s\n", $$1, $$2 }' | sort

test: $(TEST_TARGETS) ## set up, then run every test suite
	@echo "make test: all suites passed ($(words $(TEST_TARGETS)) suites)"

bench: $(BENCH_TARGETS) ## figures: ns and instructions per step, peers in the same run
	@test -n "$(BENCH_TARGETS)" || { echo "make bench: not built yet" >&2; exit 1; }

size: $(SIZE_TARGETS) ## figures: flash and RAM of the firmware by component
	@test -n "$(SIZE_TARGETS)" || { echo "make size: not built yet" >&2; exit 1; }

clean: ## remove build/ and out/ (never the .venv)
	rm -rf $(CLEAN_DIRS)
