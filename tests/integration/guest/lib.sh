# lib.sh - helpers for guest scripts: bounded waits and background jobs.
# run-suite.sh writes env.sh on the results share: the host's paths.
#
# Time here is the guest's: with -icount (run-suite.sh's default) it comes
# from the instructions the emulated CPU runs, and an idle CPU skips to its
# next timer. Host load cannot make a guest deadline late, but a wait for
# the host (a file read over 9p: Python starting, a copy to the results
# share) lets the clock skip ahead once per read, so a bound that covers
# such reads is generous (300 s of guest time took under 10 s of host time
# on a quiet machine); the host's bound is run_vm.py --timeout.
. "$RESULTS/env.sh"
PY=$RBVM_PY
HERE=$ROBUTT_ROOT/tests/integration

# wait_file FILE SECONDS: poll (10 Hz) until FILE exists; 1 on timeout.
wait_file() {
    n=0
    while [ ! -s "$1" ]; do
        n=$((n + 1))
        [ "$n" -gt $(($2 * 10)) ] && { echo "RBVM: timeout waiting for $1"; return 1; }
        sleep 0.1
    done
}

# finish_job PID S: let a job that ends by itself (sim_drives.py
# --idle-exit) end, up to S s, then stop_job it.
finish_job() {
    n=0
    while kill -0 "$1" 2>/dev/null && [ "$n" -lt $(($2 * 10)) ]; do
        n=$((n + 1))
        sleep 0.1
    done
    stop_job "$1"
}

# stop_job PID: SIGTERM, up to 30 s (its last writes may go over 9p),
# then SIGKILL; returns the job's status.
stop_job() {
    kill -TERM "$1" 2>/dev/null
    n=0
    while kill -0 "$1" 2>/dev/null; do
        n=$((n + 1))
        [ "$n" -gt 300 ] && { kill -KILL "$1" 2>/dev/null; break; }
        sleep 0.1
    done
    wait "$1" 2>/dev/null
}

# start_capture NAME: candump -L vcan0 > $RESULTS/NAME.log in the background.
start_capture() {
    candump -L vcan0 > "$RESULTS/$1.log" &
    CAPTURE_PID=$!
    sleep 0.2
}

# start_drives NAME ARGS...: the simulated drives in the background; their
# decoded setpoints go to the guest's tmpfs (keep_setpoints copies them).
start_drives() {
    name=$1; shift
    rm -f "$RBVM_TMP/$name.ready"
    "$PY" "$HERE/sim_drives.py" --can vcan0 --ready-file "$RBVM_TMP/$name.ready" \
        --setpoints "$RBVM_TMP/$name-setpoints.jsonl" "$@" 2> "$RESULTS/$name-drives.err" &
    DRIVES_PID=$!
    wait_file "$RBVM_TMP/$name.ready" 300
}

# keep_setpoints NAME: copy the decoded setpoints to the results share.
keep_setpoints() {
    cp "$RBVM_TMP/$1-setpoints.jsonl" "$RESULTS/$1-setpoints.jsonl" 2>/dev/null
}
