#!/bin/sh
# run-suite.sh - the whole SocketCAN suite: fetch/unpack Debian's kernel
# (cached in build/vm/), build the initramfs when stale, boot the guest
# once (guest/suite.sh), then make the assertions on its results with
# pytest (check_socketcan.py). Run from the repository root; `make
# test-socketcan` calls it. Env: BUILD (build), PY (.venv/bin/python),
# VM_TIMEOUT (seconds of host time, default 600), VM_BOOT_TIMEOUT (default
# 120), VM_ICOUNT (the guest's clock from its instruction count, 2**N ns an
# instruction, default 0; empty: the host's clock, docs/socketcan.md),
# VM_NICE (qemu's nice value when run as root, default -10), VM_MEM
# (guest memory, default 512M).
# Another suite on the same guest: SUITE (results in $BUILD/$SUITE/,
# default socketcan), GUEST_SCRIPT (default guest/suite.sh) and CHECKS
# (the pytest files run on its results).
set -eu
me=tests/integration/run-suite.sh
ROOT=$(pwd)
BUILD=${BUILD:-build}
PY=${PY:-$ROOT/.venv/bin/python}
VM=$ROOT/$BUILD/vm
SUITE=${SUITE:-socketcan}
GUEST_SCRIPT=${GUEST_SCRIPT:-tests/integration/guest/suite.sh}
CHECKS=${CHECKS:-tests/integration/test_sim_drives.py tests/integration/test_robot_xml.py tests/integration/check_socketcan.py}
RES=$ROOT/$BUILD/$SUITE/results
T0=$(date +%s.%N)
[ -x "$PY" ] || { echo "$me:${LINENO:-0}: error: no $PY (make venv)" >&2; exit 2; }
[ -f tests/integration/guest/suite.sh ] || { echo "$me:${LINENO:-0}: error: run me from the repository root" >&2; exit 2; }

kver=$(sh tests/integration/vm-kernel.sh "$VM")
kdir=$VM/kernel
initrd=$VM/initramfs-$kver.cpio.gz
if [ ! -s "$initrd" ] || [ tests/integration/vm-initramfs.sh -nt "$initrd" ] || [ "$VM/kernel.pkg" -nt "$initrd" ]; then
    sh tests/integration/vm-initramfs.sh "$kdir" "$kver" "$initrd"
fi
rm -rf "$RES"
mkdir -p "$RES"
# The guest runs the host's binaries from the host's paths: tell it where.
{
    echo "ROBUTT_ROOT=$ROOT"
    echo "ROBUTT_SIM=$ROOT/$BUILD/host/robutt-sim"
    echo "ROBUTT_BUILD=$ROOT/$BUILD"
    echo "RBVM_PY=$PY"
} > "$RES/env.sh"
VM_ICOUNT=${VM_ICOUNT-0}
rc=0
"$PY" tests/integration/run_vm.py --kernel "$kdir/boot/vmlinuz-$kver" --initrd "$initrd" \
    --kmods "$kdir/lib/modules/$kver" --results "$RES" \
    --script "$ROOT/$GUEST_SCRIPT" --quiet \
    --boot-timeout "${VM_BOOT_TIMEOUT:-120}" --timeout "${VM_TIMEOUT:-600}" --nice "${VM_NICE:--10}" \
    --mem "${VM_MEM:-512M}" ${VM_ICOUNT:+--icount "$VM_ICOUNT"} || rc=$?
if [ "$rc" != 0 ]; then
    echo "$me:${LINENO:-0}: error: the guest run failed (rc $rc); console: $RES/console.log" >&2
    tail -n 30 "$RES/console.log" >&2 || true
    exit 1
fi
prc=0
# shellcheck disable=SC2086 # CHECKS is a list of files
ROBUTT_SC_RESULTS=$RES "$PY" -m pytest -q -p no:cacheprovider $CHECKS || prc=$?
[ -f "$BUILD/$SUITE/figures.json" ] && echo "test-$SUITE figures: $(tr -d '\n' < "$BUILD/$SUITE/figures.json")"
echo "test-$SUITE: wall time $(echo "$(date +%s.%N) $T0" | awk '{ printf "%.1f", $1 - $2 }') s (figures: $BUILD/$SUITE/figures.json)"
exit "$prc"
