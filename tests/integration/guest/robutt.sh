# robutt.sh - sourced by suite.sh: Robutt's own master (build/host/robutt-sim
# replay ENV --can vcan0) against the simulated drives on vcan0:
#   robutt-run     boot, enable, run on the recorded environment; once node 1
#                  has reported operation enabled for ROBUTT_SC_RUN_PERIODS
#                  periods (the ramp has settled), node 1's process is killed
#                  (SIGKILL) and the master must stop the other two
#                  (check_socketcan.py measures how fast);
#   robutt-replay  the master's frames of that capture, played back with
#                  canplayer to fresh simulated drives, which must decode
#                  the same setpoints.
# Node 1 runs in its own process (the one killed), nodes 2 and 3 in another.
#
# Real time under TCG: the guest has one emulated CPU and the host may be
# busy, so (measured, docs/socketcan.md) robutt-sim runs SCHED_FIFO above the
# drives, both are warmed up first (a log-mode run of robutt-sim with ASLR
# off, so that TCG's translations are reused; sim_drives.py runs its own code
# path off the bus), and everything is written to the guest's tmpfs and
# copied to the results share at the end. When the master stops *before* the
# kill (start-up or run: a stall of the emulated CPU made it miss TPDOs or a
# heartbeat), the attempt is recorded in robutt-attempts with robutt-sim's
# reason and the run is made again, at most ROBUTT_SC_ATTEMPTS (5) times; the
# checks run on the last attempt and figures.json lists every attempt.
SIM=$ROBUTT_SIM
# The recording: target-ahead.xml's snapshot (target 2 m ahead, still),
# held for 10 s. The 3 s of the file itself left too little slack: under a
# loaded host the poll below saw node 1's RUN_PERIODS TPDOs late, the kill
# came ~1 s after they were reached, and the recording ended before the
# master could detect the loss (robutt-sim exit 0, capture too short); at
# load 2 the poll, which runs below the real-time processes, once took 5 s.
# Only the run's length differs (the master keeps the robot stopped to the
# end of the recording, so the suite takes a few seconds more).
ENV_XML=$RBVM_TMP/target-ahead-10s.xml
grep -m 1 '<object t="0.00">' "$ROBUTT_ROOT/tests/replay/envs/target-ahead.xml" |
    awk '{ print "<?xml version=\"1.0\"?>"; print "<recording>"
           for (i = 0; i <= 1000; i++) { l = $0; sub(/t="0.00"/, sprintf("t=\"%d.%02d\"", i / 100, i % 100), l); print l }
           print "</recording>" }' > "$ENV_XML"
# MARMOT itself, packed (mk/60-socketcan.mk)
KB_IMAGE=$ROBUTT_BUILD/socketcan-kb.rbk
RUN_PERIODS=${ROBUTT_SC_RUN_PERIODS:-150}
ATTEMPTS=${ROBUTT_SC_ATTEMPTS:-5}
EV=$RESULTS/robutt-events
now() { cut -d' ' -f1 /proc/uptime; }

if [ ! -x "$SIM" ] || [ ! -s "$KB_IMAGE" ]; then
    echo "$SIM or $KB_IMAGE is not built (make host, make test-socketcan)" > "$RESULTS/robutt-sim.err"
    phase robutt-run 127
    phase robutt-replay 127
else
    echo 0 > /proc/sys/kernel/randomize_va_space
    # room for a burst in every socket (robutt-sim reads its socket once a period)
    echo 4194304 > /proc/sys/net/core/rmem_default
    echo 4194304 > /proc/sys/net/core/rmem_max
    # and in the kernel's receive backlog (a stalled guest catches up in a burst)
    echo 100000 > /proc/sys/net/core/netdev_max_backlog
    # warm-up: the same binary, the same input, log mode (no bus)
    "$SIM" replay "$ENV_XML" --kb "$KB_IMAGE" --out $RBVM_TMP/warm-out --quiet > /dev/null 2>&1
    echo "$(now) warm-up done" >> "$EV"
    : > "$RESULTS/robutt-attempts"
    ok=96
    k=0
    while [ "$k" -lt "$ATTEMPTS" ]; do
        k=$((k + 1))
        rm -rf $RBVM_TMP/rs && mkdir -p $RBVM_TMP/rs
        # the capture real-time above all, with room in its socket: the
        # checks read it, and a starved candump drops frames (download.sh)
        chrt -f 60 candump -L -r 4194304 vcan0 > $RBVM_TMP/rs/bus.log &
        CAPTURE_PID=$!
        sleep 0.2
        for g in a b; do
            nodes=1; [ "$g" = b ] && nodes=2,3
            rm -f "$RBVM_TMP/$g.ready"
            chrt -f 40 "$PY" "$HERE/sim_drives.py" --can vcan0 --nodes "$nodes" --ready-file "$RBVM_TMP/$g.ready" \
                --idle-exit 2 \
                --setpoints "$RBVM_TMP/rs/setpoints-$g.jsonl" 2> "$RBVM_TMP/rs/drives-$g.err" &
            eval "PID_$g=\$!"
        done
        ok=0
        wait_file $RBVM_TMP/a.ready 300 || ok=97
        wait_file $RBVM_TMP/b.ready 300 || ok=97
        echo "$(now) attempt $k: drives ready (ok=$ok)" >> "$EV"
        chrt -f 50 "$SIM" replay "$ENV_XML" --kb "$KB_IMAGE" --can vcan0 --can-log $RBVM_TMP/rs/master.log \
            --out $RBVM_TMP/rs/out > $RBVM_TMP/rs/sim.out 2> $RBVM_TMP/rs/sim.err &
        SIM_PID=$!
        # bounded wait (40 s) for RUN_PERIODS TPDO1 of node 1 in operation
        # enabled (statusword 0x0637 / 0x0237); a quick stop (controlword
        # 0x0002) before that means the master stopped on its own
        n=0
        why=""
        while [ "$ok" = 0 ]; do
            n=$((n + 1))
            if grep -qE ' 20[123]#0200' $RBVM_TMP/rs/bus.log; then why="master stopped before the kill"; ok=95; break; fi
            [ "$(grep -cE ' 181#37(06|02)' $RBVM_TMP/rs/bus.log)" -ge "$RUN_PERIODS" ] && break
            if ! kill -0 "$SIM_PID" 2>/dev/null; then why="robutt-sim ended before the kill"; ok=95; break; fi
            [ "$n" -gt 200 ] && { why="no steady run within 40 s"; ok=98; break; }
            sleep 0.2
        done
        echo "$(now) attempt $k: kill node 1 (ok=$ok $why)" >> "$EV"
        kill -KILL "$PID_a"
        # the master stops the robot and robutt-sim ends with the recording (bounded: 30 s)
        n=0
        while kill -0 "$SIM_PID" 2>/dev/null; do
            n=$((n + 1))
            [ "$n" -gt 300 ] && { kill -TERM "$SIM_PID"; ok=99; why="robutt-sim did not end"; break; }
            sleep 0.1
        done
        wait "$SIM_PID"; simrc=$?
        echo "$(now) attempt $k: robutt-sim exit $simrc" >> "$EV"
        # nodes 2 and 3 end once they have read the whole run (bounded: 20 s)
        finish_job "$PID_b" 20
        wait "$PID_a" 2>/dev/null
        stop_job "$CAPTURE_PID"
        echo "$k $ok $simrc $(head -n 1 $RBVM_TMP/rs/sim.err) $why" >> "$RESULTS/robutt-attempts"
        if [ "$ok" != 95 ]; then
            break
        fi
        # keep the failed attempt's capture for the report, then try again
        cp $RBVM_TMP/rs/bus.log "$RESULTS/robutt-attempt$k.log"
        cat $RBVM_TMP/rs/drives-a.err $RBVM_TMP/rs/drives-b.err > "$RESULTS/robutt-attempt$k-drives.err" 2>/dev/null
    done
    cp $RBVM_TMP/rs/bus.log "$RESULTS/robutt.log"
    cp $RBVM_TMP/rs/master.log "$RESULTS/robutt-master.log" 2>/dev/null
    cp $RBVM_TMP/rs/sim.out "$RESULTS/robutt-sim.out"
    cp $RBVM_TMP/rs/sim.err "$RESULTS/robutt-sim.err"
    cp $RBVM_TMP/rs/setpoints-a.jsonl "$RESULTS/robutt-n1-setpoints.jsonl" 2>/dev/null
    cp $RBVM_TMP/rs/setpoints-b.jsonl "$RESULTS/robutt-n23-setpoints.jsonl" 2>/dev/null
    cat $RBVM_TMP/rs/drives-a.err $RBVM_TMP/rs/drives-b.err > "$RESULTS/robutt-drives.err" 2>/dev/null
    mkdir -p "$RESULTS/robutt-out" && cp $RBVM_TMP/rs/out/*.xml "$RESULTS/robutt-out/" 2>/dev/null
    phase robutt-run "$ok"

    # canplayer: the master's frames only, to fresh drives (all three in one process)
    "$PY" -c "
import sys; sys.path.insert(0, '$ROBUTT_ROOT/tests/replay'); import canlog
fr = [f for f in canlog.read_log('$RBVM_TMP/rs/bus.log') if not canlog.is_drive_frame(f, {1, 2, 3})]
canlog.write_log('$RBVM_TMP/master-only.log', fr)
"
    chrt -f 60 candump -L -r 4194304 vcan0 > $RBVM_TMP/rs/replay.log &
    CAPTURE_PID=$!
    sleep 0.2
    rm -f $RBVM_TMP/r.ready
    chrt -f 40 "$PY" "$HERE/sim_drives.py" --can vcan0 --nodes 1,2,3 --ready-file $RBVM_TMP/r.ready --idle-exit 2 \
        --setpoints $RBVM_TMP/rs/replay-setpoints.jsonl 2> "$RESULTS/robutt-replay-drives.err" &
    DRIVES_PID=$!
    if wait_file $RBVM_TMP/r.ready 300; then
        echo "$(now) canplayer start" >> "$EV"
        timeout 60 chrt -f 50 canplayer -I $RBVM_TMP/master-only.log vcan0=vcan0; rc=$?
        echo "$(now) canplayer exit $rc" >> "$EV"
    else
        rc=97
    fi
    finish_job "$DRIVES_PID" 20
    stop_job "$CAPTURE_PID"
    cp /proc/net/softnet_stat "$RESULTS/softnet_stat"
    cp $RBVM_TMP/rs/replay.log "$RESULTS/robutt-replay.log"
    cp $RBVM_TMP/rs/replay-setpoints.jsonl "$RESULTS/robutt-replay-setpoints.jsonl" 2>/dev/null
    phase robutt-replay "$rc"
fi
