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

# The knowledge robutt-sim runs in the guest (by --kb): MARMOT with the
# master's CANopen supervision loosened to what an emulated CPU needs (TPDO1
# 1 s instead of 30 ms, the drives' heartbeats 1.5 s instead of 120 ms, the
# drives' watch on the master 1 s instead of 50 ms, an SDO answer 500 ms
# instead of 50, start-up 10 s and enabling 5 s instead of 2 and 0.5, the
# environment 1 s instead of 100 ms), and
# half the frame rate (a 20 ms control period, heartbeats every 40 and
# 100 ms). TCG stalls the one emulated CPU when the host is busy, and the
# drives' Python (about 3 ms a frame then) falls behind: measured on
# 2026-12-17, node 1's TPDO1 gaps reached 107 ms on a quiet host and
# 300-850 ms (once 2.3 s) beside two engineers' builds; looser limits of
# 100 / 300 / 200 ms and then 400 / 600 / 500 ms lost whole runs. MARMOT's
# own timing is checked frame by frame, deterministically, in test-canopen
# and test-replay; here the checks read the limits from this robot.xml
# (KB=...), so what they assert (the boot sequence, one SYNC and three
# RPDOs a period, the kinematics, the stop within two periods of the
# detection) is unchanged.
SC_KB := $(BUILD)/socketcan-kb
# tag:MARMOT's value:the guest's value, each applied and then checked
SC_LOOSE := pdo_timeout:30:1000 drive_timeout:120:1500 master_timeout:50:1000 sdo_timeout:50:500 \
  boot_timeout:2000:10000 enable_timeout:500:5000 control_period:10:20 master_period:20:40 \
  drive_period:50:100 environment_timeout:100:1000
sc_field = $(word $(1),$(subst :, ,$(2)))
SC_SED := $(foreach l,$(SC_LOOSE),-e 's|<$(call sc_field,1,$l)>$(call sc_field,2,$l)<|<$(call sc_field,1,$l)>$(call sc_field,3,$l)<|')
$(SC_KB)/kb.xml: $(wildcard knowledge/marmot/*.xml) mk/60-socketcan.mk
	@rm -rf $(@D) && mkdir -p $(@D) && cp knowledge/marmot/*.xml $(@D)/
	@sed -i $(SC_SED) $(@D)/robot.xml
	@$(foreach l,$(SC_LOOSE),grep -q '<$(call sc_field,1,$l)>$(call sc_field,3,$l)<' $(@D)/robot.xml || { echo "mk/60-socketcan.mk: error: knowledge/marmot/robot.xml no longer has <$(call sc_field,1,$l)>$(call sc_field,2,$l)<, which SC_LOOSE loosens" >&2; rm -rf $(@D); exit 2; };) true
$(SC_KB).rbk: $(SC_KB)/kb.xml $(wildcard generator/robutt_gen/*.py) | venv
	$(call quiet,PACK,$@)$(PY) -m robutt_gen pack $(SC_KB) -o $@ > /dev/null

BESIDE_PREP += deps venv $(SC_HOST_DEP) $(SC_KB).rbk vm
test-socketcan: deps venv $(SC_HOST_DEP) $(SC_KB).rbk ## real SocketCAN: robutt-sim + simulated drives on vcan0 in a QEMU guest
	@BUILD=$(BUILD) PY=$(abspath $(PY)) KB=$(SC_KB) sh tests/integration/run-suite.sh

test-replay: venv $(SC_HOST_DEP) ## CAN frame replay cases (tests/replay/cases) compared frame by frame
	@mkdir -p $(BUILD)/replay
	ROBUTT_BUILD=$(BUILD) $(PY) -m pytest -q -p no:cacheprovider tests/replay

replay-case: venv $(SC_HOST_DEP) ## NAME=... LOG=candump.log [ENV=recording] [NODES=1,2,3]: make a replay case
	@test -n "$(NAME)" -a -n "$(LOG)" || { echo "usage: make replay-case NAME=case LOG=bus.log [ENV=...] [NODES=1,2,3]" >&2; exit 2; }
	$(PY) tests/replay/record_case.py --name "$(NAME)" --log "$(LOG)" $(if $(ENV),--env "$(ENV)") \
	  $(if $(NODES),--nodes "$(NODES)") --sim $(BUILD)/host/robutt-sim
