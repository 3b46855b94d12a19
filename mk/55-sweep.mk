# robutt-sweep (issue 16): seeded scenario families (host_sim/sweep/robutt_sweep,
# installed editable into the .venv by mk/10-setup.mk) and sweeps of robutt-sim
# over them on every core or a Dask cluster. docs/sweep.md.
#
#   make sweep                         KB on 1,000 clutter + 200 of every other family, out/sweep/
#   make sweep SWEEP_SEED=7 SWEEP_WORKERS=1 SWEEP_CLUTTER=10000

TEST_TARGETS += test-sweep

SWEEP_SEED ?= 1
SWEEP_CLUTTER ?= 1000
SWEEP_COUNT ?= 200
SWEEP_WORKERS ?=
SWEEP_FAMILIES := clutter:$(SWEEP_CLUTTER) $(addsuffix :$(SWEEP_COUNT),paper sparse corridor gap crossing)

# The VFH baseline's C unit test (ASan + UBSan) needs the default KB's
# robutt_kb.h for the output roles: `make host` below generates it first.
SW_DIR := $(BUILD)/sweep-test
SW_CFLAGS := -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -Wconversion -Wshadow -Werror -pedantic -g -O1 \
  $(HOST_SAN) -Ihost_sim -I$(BUILD)/gen -Ifirmware/include

$(SW_DIR)/test_vfh: tests/sweep/test_vfh.c host_sim/hs_vfh.c host_sim/hs_vfh.h $(BUILD)/gen/robutt_kb.h
	@mkdir -p $(@D)
	$(call quiet,CCLD,$@)$(CC) $(SW_CFLAGS) -o $@ tests/sweep/test_vfh.c host_sim/hs_vfh.c -lcmocka -lm

.PHONY: test-sweep sweep
test-sweep: venv ## robutt-sweep: VFH unit, families, determinism over 1/2 workers and a real Dask cluster, faults
	$(MAKE) --no-print-directory host KB=$(HOST_DEFAULT_KB)
	$(MAKE) --no-print-directory $(SW_DIR)/test_vfh
	$(SW_DIR)/test_vfh
	ROBUTT_SIM=$(BUILD)/host/robutt-sim $(PY) -m pytest -q -p no:cacheprovider tests/sweep

sweep: venv ## sweep KB (1,000 clutter fields, 200 of each other family) with the VFH baseline: out/sweep/report.html
	$(VENV)/bin/robutt-sweep run $(KB) $(addprefix --family ,$(SWEEP_FAMILIES)) --seed $(SWEEP_SEED) \
	  --out $(OUT)/sweep $(if $(SWEEP_WORKERS),--workers $(SWEEP_WORKERS))
