# SocketCAN integration (vcan0 in a QEMU guest running Debian's kernel) and
# CAN frame replay tests, with simulated CiA 402 drives (issue 6).
# docs/socketcan.md explains both; tests/replay/README.md the replay cases.

DEB_PACKAGES += qemu-system-x86 busybox-static can-utils iproute2
TEST_TARGETS += test-socketcan test-replay
BESIDE_TARGETS += test-socketcan
CHECK_TARGETS += test-replay

.PHONY: test-socketcan test-replay replay-case vm

# robutt-sim is built first when its part exists; without it the suites
# still run what they can and then fail, saying what is missing.
SC_HOST_DEP := $(if $(HAVE_HOST),host)

vm: deps ## fetch Debian's kernel (cached in build/vm/) and build the guest initramfs
	@kver=$$(sh tests/integration/vm-kernel.sh $(BUILD)/vm) && \
	  sh tests/integration/vm-initramfs.sh $(BUILD)/vm/kernel $$kver $(BUILD)/vm/initramfs-$$kver.cpio.gz

# The knowledge robutt-sim runs in the guest (by --kb, bound at run time):
# MARMOT itself, with its own timing (a 10 ms control period; TPDO1 missing
# for 30 ms is a fault). On the host's clock the guest needed it loosened
# (a 20 ms period, 1 s TPDO1 timeout, 10 s start-up and more), because a
# stall of the emulated CPU on a busy host was a stall of the whole bus;
# on the instruction-count clock (run_vm.py --icount, docs/socketcan.md)
# it passes as it is. The checks read their limits from this robot.xml
# (KB=...).
SC_KB := knowledge/marmot
SC_IMAGE := $(BUILD)/socketcan-kb.rbk
$(SC_IMAGE): $(wildcard $(SC_KB)/*.xml) $(wildcard generator/robutt_gen/*.py) | venv
	$(call quiet,PACK,$@)$(PY) -m robutt_gen pack $(SC_KB) -o $@ > /dev/null

BESIDE_PREP += deps venv $(SC_HOST_DEP) $(SC_IMAGE) vm
test-socketcan: deps venv $(SC_HOST_DEP) $(SC_IMAGE) ## real SocketCAN: robutt-sim + simulated drives on vcan0 in a QEMU guest
	@BUILD=$(BUILD) PY=$(abspath $(PY)) KB=$(SC_KB) sh tests/integration/run-suite.sh

test-replay: venv $(SC_HOST_DEP) ## CAN frame replay cases (tests/replay/cases) compared frame by frame
	@mkdir -p $(BUILD)/replay
	ROBUTT_BUILD=$(BUILD) $(PY) -m pytest -q -p no:cacheprovider tests/replay

replay-case: venv $(SC_HOST_DEP) ## NAME=... LOG=candump.log [ENV=recording] [NODES=1,2,3]: make a replay case
	@test -n "$(NAME)" -a -n "$(LOG)" || { echo "usage: make replay-case NAME=case LOG=bus.log [ENV=...] [NODES=1,2,3]" >&2; exit 2; }
	$(PY) tests/replay/record_case.py --name "$(NAME)" --log "$(LOG)" $(if $(ENV),--env "$(ENV)") \
	  $(if $(NODES),--nodes "$(NODES)") --sim $(BUILD)/host/robutt-sim
