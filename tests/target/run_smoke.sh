#!/bin/sh
# run_smoke.sh "QEMU CMD" ELF - the harness check: expected text and status.
set -u
qemu=$1; elf=$2
out=$(timeout 60 $qemu -kernel "$elf"); rc=$?
want="smoke q=-1234567890 r=-4 mod=-3"
if [ "$rc" -ne 7 ] || [ "$out" != "$want" ]; then
    echo "tests/target/run_smoke.sh:1: error: QEMU harness: got status $rc, output '$out'; want 7, '$want'" >&2
    exit 1
fi
echo "target-qemu-smoke: semihosting output and exit status OK (mps2-an386)"
