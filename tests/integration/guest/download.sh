# download.sh - knowledge download over real SocketCAN (issue 18 part 3),
# one guest boot (runs as PID 1; run-suite.sh with SUITE=download). While
# robutt-sim replays a recording (the target 2 m ahead, 2,500 steps of
# 10 ms) with --flash on vcan0 against the simulated drives (sim_drives.py,
# nodes 1, 2, 3), running marmot.rbk by --kb (MARMOT itself, with its own
# timing: the guest's clock is its instruction count, docs/socketcan.md),
# robutt-gen upload (the canopen package; download_client.py runs its
# function in one process) sends, in turn, by block transfer:
#   1. kb-slow.rbk (another knowledge base: slower),
#   2. a corrupted copy of it (must be refused),
#   3. marmot.rbk (the default's image);
# 0x1F56 and 0x1F57 are read back with canopen after each. Segmented
# transfer is left to test-download (frame by frame on the host): robutt-sim
# answers one segment a control period, over 40 s for this image.
# Everything is written to the results share; check_download.py makes the
# assertions.
GUEST=$(dirname "$0")
. "$GUEST/prelude.sh"
. "$GUEST/lib.sh"
: > "$RESULTS/phases"
phase() { echo "$1 $2" >> "$RESULTS/phases"; echo "RBVM: phase $1 rc=$2 uptime $(cut -d' ' -f1 /proc/uptime)"; }
now() { cut -d' ' -f1 /proc/uptime; }
EV=$RESULTS/events
DL=$ROBUTT_BUILD/download
T=$RBVM_TMP/dl
mkdir -p $T

if [ ! -x "$ROBUTT_SIM" ] || [ ! -s "$DL/kb-slow.rbk" ] || [ ! -s "$DL/marmot.rbk" ]; then
    echo "missing robutt-sim or the images (make host test-download)" > "$RESULTS/missing"
    phase download 127
    rbvm_finish 0
fi
# the recording: the target 2 m straight ahead, a snapshot every control
# period of marmot.rbk (10 ms), STEPS of them; 300 for the warm-up. The
# uploads end about 10 s after the robot starts to drive (2026-12-17).
STEPS=${ROBUTT_DL_STEPS:-2500}
PERIOD=0.01
echo "$STEPS $PERIOD" > "$RESULTS/recording"
recording() {
    "$PY" -c "
row = '<object t=\"%.2f\"><target><name>T1</name><distance>2000</distance><heading>0</heading><radius>5</radius></target></object>'
print('<?xml version=\"1.0\"?>\n<recording>\n' + '\n'.join(row % (i * $PERIOD) for i in range($1)) + '\n</recording>')
" > "$2"
}
recording "$STEPS" $T/ahead.xml
recording 300 $T/warm.xml
"$PY" -c "
d = bytearray(open('$DL/kb-slow.rbk', 'rb').read()); d[len(d) // 2] ^= 0x40
open('$T/corrupt.rbk', 'wb').write(d)
"
echo 0 > /proc/sys/kernel/randomize_va_space
# room for a sub-block or two of 127 frames in every socket, robutt-sim's
# above all (it reads its socket once a control period)
echo 4194304 > /proc/sys/net/core/rmem_default
echo 4194304 > /proc/sys/net/core/rmem_max
# warm-up (TCG translations, as robutt.sh): the same binary and input, log mode
"$ROBUTT_SIM" replay $T/warm.xml --kb "$DL/marmot.rbk" --out $T/warm --quiet --flash $T/warm.bin > /dev/null 2>&1
rm -rf $T/warm
# the client: imports and a first bus open now, the uploads on $T/go
rm -f $T/client.ready $T/go
mkfifo $T/go
chrt -f 30 "$PY" "$HERE/guest/download_client.py" "$RESULTS" $T/client.ready $T/go "slow=$DL/kb-slow.rbk" \
    "corrupt=$T/corrupt.rbk" "default=$DL/marmot.rbk" > "$RESULTS/client.out" 2>&1 &
CLIENT_PID=$!
wait_file $T/client.ready 600
echo "$(now) ready" >> "$EV"

# Attempts, as robutt.sh: a stall of the emulated CPU can make the master
# miss TPDOs at start-up (it then stops the robot, as it must); such an
# attempt is recorded and made again, at most ATTEMPTS times. A stop once
# the uploads began is never retried: check_download.py fails on it.
ATTEMPTS=${ROBUTT_DL_ATTEMPTS:-4}
: > "$RESULTS/attempts"
k=0
while :; do
    k=$((k + 1))
    rm -rf $T/out $T/flash.bin $T/bus.log
    # the capture above everything (it only copies frames): a normal
    # process gets what the real-time ones leave, and a starved candump
    # loses frames at its socket (whole-bus "gaps" in bus.log)
    chrt -f 60 candump -L -r 4194304 vcan0 > $T/bus.log &
    CAPTURE_PID=$!
    sleep 0.2
    # node 1 in one process, nodes 2 and 3 in another (as robutt.sh: what
    # keeps TPDO1 on time under TCG)
    ok=0
    for g in a b; do
        nodes=1; [ "$g" = b ] && nodes=2,3
        rm -f $T/$g.ready
        chrt -f 40 "$PY" "$HERE/sim_drives.py" --can vcan0 --nodes "$nodes" --ready-file $T/$g.ready \
            --setpoints $T/setpoints-$g.jsonl 2> $T/drives-$g.err &
        eval "PID_$g=\$!"
    done
    wait_file $T/a.ready 300 || ok=97
    wait_file $T/b.ready 300 || ok=97
    chrt -f 50 "$ROBUTT_SIM" replay $T/ahead.xml --kb "$DL/marmot.rbk" --can vcan0 --flash $T/flash.bin --out $T/out \
        > $T/sim.out 2> $T/sim.err &
    SIM_PID=$!
    # the robot drives: 100 TPDO1 of node 1 in operation enabled (bounded, 40 s)
    n=0
    while [ "$ok" = 0 ] && [ "$(grep -cE ' 181#37(06|02)' $T/bus.log)" -lt 100 ]; do
        n=$((n + 1)); [ "$n" -gt 200 ] && ok=98
        grep -qE ' 20[123]#0200' $T/bus.log && ok=95 # quick stop: the master stopped
        kill -0 "$SIM_PID" 2>/dev/null || ok=95
        sleep 0.2
    done
    echo "$(now) attempt $k: driving (ok=$ok)" >> "$EV"
    echo "$k $ok $(head -n 1 $T/sim.err)" >> "$RESULTS/attempts"
    [ "$ok" = 95 ] && [ "$k" -lt "$ATTEMPTS" ] || break
    stop_job "$SIM_PID"
    stop_job "$PID_a"
    stop_job "$PID_b"
    stop_job "$CAPTURE_PID"
    cp $T/bus.log "$RESULTS/attempt$k.log"
done
if [ "$ok" = 0 ]; then
    echo "$(now) uploads start" >> "$EV"
    echo go > $T/go
    # the client runs real-time too (below the drives and robutt-sim): under
    # TCG a normal process gets what the real-time ones leave
    n=0
    while kill -0 "$CLIENT_PID" 2>/dev/null; do
        n=$((n + 1)); [ "$n" -gt 900 ] && { kill -TERM "$CLIENT_PID"; ok=94; break; }
        sleep 0.1
    done
    echo "$(now) uploads end" >> "$EV"
else
    echo stop > $T/go
fi
# robutt-sim ends with the recording (bounded: 60 s more)
n=0
while kill -0 "$SIM_PID" 2>/dev/null; do
    n=$((n + 1)); [ "$n" -gt 600 ] && { kill -TERM "$SIM_PID"; ok=99; break; }
    sleep 0.1
done
# where the guest's CPU went (fields 14, 15: user, system ticks)
for p in "$SIM_PID" "$PID_a" "$PID_b" "$CAPTURE_PID"; do cat /proc/$p/stat 2>/dev/null; done > "$RESULTS/cpu.txt"
cat /proc/stat >> "$RESULTS/cpu.txt"
wait "$SIM_PID"; echo $? > "$RESULTS/sim.rc"
echo "$(now) robutt-sim ended" >> "$EV"
stop_job "$PID_a"
stop_job "$PID_b"
stop_job "$CAPTURE_PID"
cat $T/drives-a.err $T/drives-b.err > "$RESULTS/drives.err" 2>/dev/null
cp $T/bus.log $T/sim.out $T/sim.err "$RESULTS/" 2>/dev/null
cp $T/flash.bin "$RESULTS/flash.bin" 2>/dev/null
tar -C $T -cf "$RESULTS/out.tar" out 2>/dev/null # 12,000 files: one over 9p
phase download "$ok"
rbvm_finish 0
