#!/bin/sh
# run_bitexact.sh "QEMU CMD" DIR N - run the vectors on the host build and on
# the Cortex-M4 image under QEMU, and compare the outputs byte for byte.
set -u
qemu=$1; dir=$2; n=$3
"$dir/bitexact-host" "$n" > "$dir/bitexact-host.out"; hrc=$?
# The M4 image has no argv: it always runs its default count (10000).
timeout 300 $qemu -kernel "$dir/bitexact-m4.elf" > "$dir/bitexact-m4.out"; trc=$?
if [ "$hrc" -ne 0 ] || [ "$trc" -ne 0 ]; then
    echo "tests/target/run_bitexact.sh:1: error: exit status host $hrc, target $trc" >&2
    exit 1
fi
lines=$(grep -c '' "$dir/bitexact-host.out")
if [ "$lines" -lt $((n + 2)) ]; then
    echo "tests/target/run_bitexact.sh:1: error: host printed $lines lines, want $((n + 2))" >&2
    exit 1
fi
if ! cmp -s "$dir/bitexact-host.out" "$dir/bitexact-m4.out"; then
    echo "tests/target/run_bitexact.sh:1: error: host and Cortex-M4 outputs differ; first differences:" >&2
    diff "$dir/bitexact-host.out" "$dir/bitexact-m4.out" | head -10 >&2
    exit 1
fi
echo "target-bitexact: $n vectors bit-identical host vs Cortex-M4 ($(tail -1 "$dir/bitexact-host.out"))"
