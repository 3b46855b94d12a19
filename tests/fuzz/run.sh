#!/bin/sh
# run.sh FZ_DIR HARNESS SECONDS JOBS - run one libFuzzer harness.
#
# New inputs go to FZ_DIR/work/HARNESS (never into the committed seed
# corpus tests/fuzz/corpus/HARNESS, which is read only), crashes to
# FZ_DIR/artifacts/. Appends "harness execs crashes" to FZ_DIR/summary.txt
# and fails if libFuzzer found anything.
set -u
dir=$1 h=$2 secs=$3 jobs=${4:-1}
bin=$dir/fuzz_$h
seeds=tests/fuzz/corpus/$h
work=$dir/work/$h
art=$dir/artifacts/$h/
log=$dir/log-$h.txt
# artifacts are this run's findings only: old ones were reported by the run that made them
rm -rf "$art"
mkdir -p "$work" "$art"
if [ "$jobs" -gt 1 ]; then
    extra="-fork=$jobs"
else
    extra=""
fi
# a knowledge image is bigger than the other harnesses' inputs
maxlen=8192
[ "$h" = kbbind ] && maxlen=32768
# shellcheck disable=SC2086
"$bin" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len="$maxlen" \
    -print_final_stats=1 -artifact_prefix="$art" $extra "$work" "$seeds" >"$log" 2>&1
rc=$?
execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
[ -n "$execs" ] || execs=$(sed -n 's/.*#\([0-9][0-9]*\).*DONE.*/\1/p' "$log" | tail -n 1)
crashes=$(find "$art" -type f | wc -l)
printf '%-9s %10s execs in %4ss  %s crash(es)  corpus %s\n' "$h" "${execs:-?}" "$secs" "$crashes" \
    "$(find "$work" -type f | wc -l)" | tee -a "$dir/summary.txt"
if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    echo "tests/fuzz/run.sh:1: error: fuzz_$h failed (exit $rc); log $log, inputs in $art" >&2
    grep -E 'ERROR|error:|SUMMARY' "$log" | head -n 20 >&2
    exit 1
fi
