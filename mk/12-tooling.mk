# The project's own tooling: the suite runner of `make test` / `make check`
# (tools/run_suites.py, tools/check.sh), tested on a throw-away Makefile.

TEST_TARGETS += test-tooling
CHECK_TARGETS += test-tooling

.PHONY: test-tooling
test-tooling: venv ## the suite runner: counts, summary table, closing line, rerun hints
	$(call quiet,PYTEST,tests/tooling)$(PY) -m pytest -q -p no:cacheprovider tests/tooling
