# Knowledge-compiler tests (tests/generator/, pytest), its figures, and the
# membership-function plots. The arm compile test needs the Cortex-M cross
# compiler, so the set-up installs it.

DEB_PACKAGES += gcc-arm-none-eabi libnewlib-arm-none-eabi
TEST_TARGETS += test-generator
CHECK_TARGETS += check-generator
BENCH_TARGETS += bench-generator

.PHONY: test-generator check-generator bench-generator plot
test-generator: deps venv ## knowledge compiler: broken-base corpus, eval, determinism, C for gcc and arm
	$(PY) -m pytest -q tests/generator

# make check's share: the same suite without the ASan + UBSan builds of the
# generated C (three quarters of its time); make test runs them.
check-generator: deps venv ## knowledge compiler without the sanitizer builds of the C (make check)
	$(PY) -m pytest -q tests/generator -k "not asan_ubsan"

bench-generator: venv ## figures: compile time of KB and of a 2,000-rule base, table bytes
	$(PY) tests/generator/figures.py $(KB)

plot: venv ## draw KB's membership functions into out/plots/<variable>.png
	$(VENV)/bin/robutt-gen plot $(KB) -o $(OUT)/plots
