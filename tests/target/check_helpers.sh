#!/bin/sh
# check_helpers.sh NM OBJ... - fail if the portable core, compiled for
# Cortex-M0+, calls a floating-point or 64-bit division helper. An object's
# undefined symbols are exactly the helpers its code calls.
set -u
nm=$1; shift
[ $# -gt 0 ] || { echo "tests/target/check_helpers.sh:1: error: no objects" >&2; exit 1; }
bad=0
for o in "$@"; do
    hits=$($nm -u "$o" | awk '{print $NF}' | grep -E '^(__aeabi_f|__aeabi_d|__aeabi_.*ldiv|__(u)?(div|mod|divmod)di[34]$)' || true)
    if [ -n "$hits" ]; then
        for h in $hits; do
            echo "$o:1: error: Cortex-M0+ build of the portable core needs $h" >&2
        done
        bad=1
    fi
done
[ $bad -eq 0 ] || exit 1
echo "target-m0plus: $# objects, no __aeabi_f*, __aeabi_d*, __aeabi_*ldiv* helpers"
