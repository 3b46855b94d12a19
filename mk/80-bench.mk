# Cross-check against fuzzylite 6 and the benchmark suite (issue 8).
# docs/fll-export.md explains the FLL mapping; bench/README.md the figures.
#
#   make test-crosscheck   Robutt vs fuzzylite on >= 10,000 random environments
#   make bench-core        ns and instructions per step, fuzzylite in the same run,
#                          scaling, compile time -> out/bench/report.md

DEB_PACKAGES += libfuzzylite-dev fuzzylite g++ valgrind
TEST_TARGETS += test-crosscheck
# beside the other suites in make test: it builds into build/crosscheck only
BESIDE_TARGETS += test-crosscheck
BESIDE_PREP += deps venv
BENCH_TARGETS += bench-core

XC_DIR := $(BUILD)/crosscheck
BENCH_DIR := $(BUILD)/bench
BENCH_OUT := $(OUT)/bench

.PHONY: test-crosscheck bench-core

test-crosscheck: deps venv ## export-fll units, then Robutt vs fuzzylite 6 on >= 10,000 random environments (ASan+UBSan)
	$(PY) -m pytest -q -p no:cacheprovider tests/crosscheck
	@sh tools/check.sh crosscheck-fuzzylite $(PY) tests/crosscheck/run.py --out $(XC_DIR)

# The engine's reference workload is the paper's MARMOT (two behaviours,
# 81 rules: the figures of issues 8 and 20, and fuzzylite runs it in
# seconds); BENCH_KB=knowledge/marmot measures the default base.
BENCH_KB ?= $(PAPER_KB)
bench-core: deps venv ## figures: Robutt vs fuzzylite ns/step and instructions/step, scaling, compile time -> out/bench/report.md (BENCH_KB)
	$(PY) bench/run.py --build $(BENCH_DIR) --out $(BENCH_OUT) --kb $(BENCH_KB)
