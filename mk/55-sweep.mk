# robutt-sweep (issue 16): seeded scenario families (host_sim/sweep/robutt_sweep,
# installed editable into the .venv by mk/10-setup.mk) and sweeps of robutt-sim
# over them on every core or a Dask cluster. docs/sweep.md.

TEST_TARGETS += test-sweep

.PHONY: test-sweep
test-sweep: venv ## robutt-sweep: families, determinism over 1/2 workers and a real Dask cluster, faults
	$(PY) -m pytest -q -p no:cacheprovider tests/sweep
