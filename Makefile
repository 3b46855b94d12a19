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

# Quiet builds: one short line per file, as kbuild and CMake print them;
# `make V=1 ...` shows every command whole. Warnings and errors are the
# tools' own output and always appear in full. In a recipe:
#   $(call quiet,CC,$@)$(CC) ...
V ?= 0
ifeq ($(V),1)
quiet =
else
quiet = @printf '  %-8s %s\n' '$(1)' '$(2)';
endif

# Fragments append to these. TEST_TARGETS are the suites of `make test`;
# CHECK_TARGETS the fast ones of `make check` (the edit loop).
DEB_PACKAGES :=
TEST_TARGETS :=
CHECK_TARGETS :=
BENCH_TARGETS :=
SIZE_TARGETS :=
# suites of TEST_TARGETS that run in a second lane beside the others: the
# QEMU guest suites (their clock is their emulated CPU's) and suites that
# build only into their own folders and time nothing; and every file they
# need, built first (BESIDE_PREP; tools/run_suites.py says why)
BESIDE_TARGETS :=
BESIDE_PREP :=
CLEAN_DIRS := $(BUILD) $(OUT)

include $(sort $(wildcard mk/*.mk))

.PHONY: help test check bench size clean

help: ## list the targets
	@echo "Robutt make targets (KB=$(KB)):"
	@# first description wins: a part's own beats mk/99-missing.mk's placeholder
	@grep -hE '^[a-zA-Z0-9_.-]+:.*## ' $(MAKEFILE_LIST) | \
	  awk -F':.*## ' '!seen[$$1]++ { printf "  %-18s %s\n", $$1, $$2 }' | sort
	@echo "While editing: make check (fast suites, under 3 min after make host)."
	@echo "Before pushing, and in CI: make test (every suite). V=1 shows full commands."

# Each suite runs alone with its log in build/test-logs/SUITE.log; the
# summary table and the `N passed, N failed` line come at the end
# (tools/run_suites.py). `+` hands make's jobserver on, so `make -j2 test`
# builds each suite in parallel; the suites themselves run one at a time,
# BESIDE_TARGETS in a second lane beside the others.
TEST_LOGS := $(BUILD)/test-logs
test: setup ## set up, then run every suite (about 17 min on a fresh clone; summary table at the end)
	+@$(PY) tools/run_suites.py --title "make test" --log-dir $(TEST_LOGS) \
	  --prep beside-prep $(addprefix --beside ,$(BESIDE_TARGETS)) $(TEST_TARGETS)

.PHONY: beside-prep
beside-prep: $(BESIDE_PREP)

check: setup ## the fast suites for the edit loop (under 3 min after `make host`)
	+@$(PY) tools/run_suites.py --title "make check" --log-dir $(TEST_LOGS) $(CHECK_TARGETS)

bench: $(BENCH_TARGETS) ## figures: Cortex-M4 instructions per step (the headline, bench-target), x86 ns and instructions against fuzzylite
	@test -n "$(BENCH_TARGETS)" || { echo "make bench: not built yet" >&2; exit 1; }

size: $(SIZE_TARGETS) ## figures: flash and RAM of the firmware by component
	@test -n "$(SIZE_TARGETS)" || { echo "make size: not built yet" >&2; exit 1; }

clean: ## remove build/ and out/ (never the .venv)
	rm -rf $(CLEAN_DIRS)
