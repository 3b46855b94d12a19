# suite.sh - the whole SocketCAN suite in one guest boot (runs as PID 1).
# Each phase writes its logs to the results share; the host-side pytest
# (tests/integration/check_socketcan.py) makes the assertions. A phase's
# exit status is recorded in $RESULTS/phases, one "name rc" a line.
GUEST=$(dirname "$0")
. "$GUEST/prelude.sh"
. "$GUEST/lib.sh"
: > "$RESULTS/phases"
phase() { echo "$1 $2" >> "$RESULTS/phases"; echo "RBVM: phase $1 rc=$2 uptime $(cut -d' ' -f1 /proc/uptime)"; }

# 1. kernel path: candump sees cansend through vcan0 (can, can-raw, vcan)
start_capture smoke
cansend vcan0 123#DEADBEEF
sleep 0.2
stop_job "$CAPTURE_PID"
grep -q " vcan0 123#DEADBEEF\$" "$RESULTS/smoke.log"; phase smoke $?

# 2. the simulated drives (on python-can here) against the stand-in master
#    (SDO abort on node 2)
start_capture selftest
if start_drives selftest --python-can --nodes 1,2,3 --abort 2:6083:00:06090030; then
    "$PY" "$HERE/fixtures/mini_master.py" --can vcan0 --expect-abort 2:6083 \
        > "$RESULTS/selftest-master.out" 2>&1
    rc=$?
else
    rc=97
fi
sleep 0.1
stop_job "$DRIVES_PID"
stop_job "$CAPTURE_PID"
keep_setpoints selftest
phase selftest $rc

# 3. frame delivery to a real-time reader while a lower real-time task
#    computes (fixtures/delivery_probe.py; prelude.sh says why it matters)
PROBE="$HERE/fixtures/delivery_probe.py"
rm -f "$RBVM_TMP/probe.ready"
chrt -f 40 "$PY" "$PROBE" read "$RBVM_TMP/probe.ready" 300 > "$RESULTS/delivery.out" 2>&1 &
PROBE_PID=$!
if wait_file "$RBVM_TMP/probe.ready" 300; then
    chrt -f 30 "$PY" "$PROBE" hog 0.5 0.3 3000 &
    HOG_PID=$!
    chrt -f 50 "$PY" "$PROBE" send 300
    wait "$PROBE_PID"
    rc=$?
    wait "$HOG_PID" || rc=96
else
    rc=97
fi
phase delivery $rc

# 4. Robutt's master (when built): see robutt.sh
if [ -f "$HERE/guest/robutt.sh" ]; then
    . "$HERE/guest/robutt.sh"
fi
rbvm_finish 0
