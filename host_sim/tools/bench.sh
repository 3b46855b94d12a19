#!/bin/sh
# bench.sh SIM - steps per second of `robutt-sim run` on the paper's cases,
# with plots, traces and logs off (a figure, not a test).
set -eu
sim=${1:-build/host/robutt-sim}
for s in paper-T-0.01 paper-T50-0.01 paper-T5 paper-T9; do
    f=host_sim/scenarios/$s.xml
    # 20 repetitions of the whole run, timed by the shell's clock
    t0=$(date +%s%N)
    loops=0
    i=0
    while [ $i -lt 20 ]; do
        n=$("$sim" run "$f" --quiet --timeout-loops 600 --result /dev/stdout | sed -n 's/.*"loops": \([0-9]*\).*/\1/p')
        loops=$((loops + n))
        i=$((i + 1))
    done
    t1=$(date +%s%N)
    awk -v s="$s" -v l="$loops" -v ns="$((t1 - t0))" \
        'BEGIN { printf "%-16s %7d loops  %8.0f steps/s (whole process: start-up, parsing, world)\n", s, l, l / (ns / 1e9) }'
done
