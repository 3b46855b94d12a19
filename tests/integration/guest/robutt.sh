# robutt.sh - sourced by suite.sh: Robutt's own master (build/host/robutt-sim)
# against three simulated drives (one process each) on vcan0.
#   robutt-run     boot, enable, run on the recorded environment; once all
#                  three report operation enabled for 25 periods, node 1's
#                  process is killed (SIGKILL) and the master must stop the
#                  other two (check_socketcan.py measures how fast);
#   robutt-replay  the master's frames of that capture, played back with
#                  canplayer to fresh simulated drives, which must decode
#                  the same setpoints.
SIM=$ROBUTT_SIM
ENV_XML=$ROBUTT_ROOT/tests/replay/envs/target-ahead.xml
if [ ! -x "$SIM" ]; then
    echo "$SIM is not built (make host)" > "$RESULTS/robutt.err"
    phase robutt-run 127
else
    start_capture robutt
    D=""
    ok=0
    for n in 1 2 3; do
        start_drives "robutt-n$n" --nodes "$n" || ok=97
        D="$D $DRIVES_PID"
    done
    set -- $D
    KILLED=$1
    echo "$(cut -d' ' -f1 /proc/uptime) robutt-sim start" >> "$RESULTS/robutt-events"
    "$SIM" replay "$ENV_XML" --can vcan0 --can-log "$RESULTS/robutt-master.log" \
        --out "$RESULTS/robutt-out" > "$RESULTS/robutt-sim.out" 2> "$RESULTS/robutt-sim.err" &
    SIM_PID=$!
    # bounded wait (30 s) for 75 TPDO1 in operation enabled (statusword 0x0637 / 0x0237)
    n=0
    while [ "$(grep -cE ' 18[123]#3[7](06|02)' "$RESULTS/robutt.log")" -lt 75 ]; do
        n=$((n + 1))
        if [ "$n" -gt 300 ] || ! kill -0 "$SIM_PID" 2>/dev/null; then ok=98; break; fi
        sleep 0.1
    done
    echo "$(cut -d' ' -f1 /proc/uptime) kill node 1 (ok=$ok)" >> "$RESULTS/robutt-events"
    kill -KILL "$KILLED"
    # the master stops the robot, then robutt-sim ends (bounded: 30 s)
    n=0
    while kill -0 "$SIM_PID" 2>/dev/null; do
        n=$((n + 1))
        [ "$n" -gt 300 ] && { kill -TERM "$SIM_PID"; ok=99; break; }
        sleep 0.1
    done
    wait "$SIM_PID"; simrc=$?
    echo "$(cut -d' ' -f1 /proc/uptime) robutt-sim exit $simrc" >> "$RESULTS/robutt-events"
    sleep 0.2
    for p in $D; do stop_job "$p"; done
    stop_job "$CAPTURE_PID"
    phase robutt-run "$ok"

    # canplayer: the master's frames only, to fresh drives (all three in one process)
    "$PY" -c "
import sys; sys.path.insert(0, '$ROBUTT_ROOT/tests/replay'); import canlog
fr = [f for f in canlog.read_log('$RESULTS/robutt.log') if not canlog.is_drive_frame(f, {1, 2, 3})]
canlog.write_log('/tmp/master-only.log', fr)
"
    start_capture robutt-replay
    if start_drives robutt-replay --nodes 1,2,3; then
        timeout 60 canplayer -I /tmp/master-only.log vcan0=vcan0; rc=$?
    else
        rc=97
    fi
    sleep 0.2
    stop_job "$DRIVES_PID"
    stop_job "$CAPTURE_PID"
    phase robutt-replay "$rc"
fi
