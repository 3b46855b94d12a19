# download.sh - knowledge download over real SocketCAN (issue 18 part 3),
# one guest boot (runs as PID 1; run-suite.sh with SUITE=download). While
# robutt-sim replays a 60 s recording (the target 2 m ahead) with --flash
# on vcan0 against the simulated drives (sim_drives.py, nodes 1, 2, 3),
# robutt-gen upload (the canopen package) sends, in turn:
#   1. kb-slow.rbk by block transfer (another knowledge base: slower),
#   2. a corrupted copy of it by block transfer (must be refused),
#   3. marmot.rbk (the default's image) by segmented transfer;
# 0x1F56 is read back with canopen after each. Everything is written to
# the results share; check_download.py makes the assertions.
GUEST=$(dirname "$0")
. "$GUEST/prelude.sh"
. "$GUEST/lib.sh"
: > "$RESULTS/phases"
phase() { echo "$1 $2" >> "$RESULTS/phases"; echo "RBVM: phase $1 rc=$2 uptime $(cut -d' ' -f1 /proc/uptime)"; }
now() { cut -d' ' -f1 /proc/uptime; }
EV=$RESULTS/events
DL=$ROBUTT_BUILD/download
GEN="$PY -m robutt_gen"
T=$RBVM_TMP/dl
mkdir -p $T

readback() { # NAME: 0x1F56 and 0x1F57 of node 127, read with canopen
    "$PY" -c "
import struct, canopen
n = canopen.Network(); n.connect(interface='socketcan', channel='vcan0')
node = canopen.RemoteNode(127, canopen.ObjectDictionary()); n.add_node(node); node.sdo.RESPONSE_TIMEOUT = 5.0
print('0x%08X 0x%08X' % (struct.unpack('<I', node.sdo.upload(0x1F56, 1))[0], struct.unpack('<I', node.sdo.upload(0x1F57, 1))[0]))
n.disconnect()
" > "$RESULTS/readback-$1.out" 2>&1
}

if [ ! -x "$ROBUTT_SIM" ] || [ ! -s "$DL/kb-slow.rbk" ] || [ ! -s "$DL/marmot.rbk" ]; then
    echo "missing robutt-sim or the images (make host test-download)" > "$RESULTS/missing"
    phase download 127
    rbvm_finish 0
fi
# the recording: 60 s of the target 2 m straight ahead, a snapshot every 10 ms
"$PY" -c "
row = '<object t=\"%.2f\"><target><name>T1</name><distance>2000</distance><heading>0</heading><radius>5</radius></target></object>'
print('<?xml version=\"1.0\"?>\n<recording>\n' + '\n'.join(row % (i / 100) for i in range(6000)) + '\n</recording>')
" > $T/ahead.xml
"$PY" -c "
d = bytearray(open('$DL/kb-slow.rbk', 'rb').read()); d[len(d) // 2] ^= 0x40
open('$T/corrupt.rbk', 'wb').write(d)
"
echo 0 > /proc/sys/kernel/randomize_va_space
"$ROBUTT_SIM" replay $T/ahead.xml --out $T/warm --quiet > /dev/null 2>&1 # warm-up (TCG translations)
rm -rf $T/warm
echo "$(now) ready" >> "$EV"

candump -L vcan0 > $T/bus.log &
CAPTURE_PID=$!
sleep 0.2
rm -f $T/drives.ready
chrt -f 40 "$PY" "$HERE/sim_drives.py" --can vcan0 --nodes 1,2,3 --ready-file $T/drives.ready \
    --setpoints $T/setpoints.jsonl 2> $T/drives.err &
DRIVES_PID=$!
ok=0
wait_file $T/drives.ready 30 || ok=97
chrt -f 50 "$ROBUTT_SIM" replay $T/ahead.xml --can vcan0 --flash $T/flash.bin --out $T/out \
    > $T/sim.out 2> $T/sim.err &
SIM_PID=$!
# the robot drives: 100 TPDO1 of node 1 in operation enabled (bounded, 40 s)
n=0
while [ "$ok" = 0 ] && [ "$(grep -cE ' 181#37(06|02)' $T/bus.log)" -lt 100 ]; do
    n=$((n + 1)); [ "$n" -gt 200 ] && ok=98
    kill -0 "$SIM_PID" 2>/dev/null || ok=95
    sleep 0.2
done
echo "$(now) driving (ok=$ok)" >> "$EV"
up() { # NAME ARGS...: one upload, its output and exit code
    name=$1; shift
    echo "$(now) upload $name start" >> "$EV"
    $GEN upload "$@" --can vcan0 --node 127 > "$RESULTS/upload-$name.out" 2>&1
    echo $? > "$RESULTS/upload-$name.rc"
    echo "$(now) upload $name end" >> "$EV"
    sleep 1
    readback "$name"
}
if [ "$ok" = 0 ]; then
    up slow "$DL/kb-slow.rbk"
    up corrupt "$T/corrupt.rbk"
    up default "$DL/marmot.rbk" --segmented
fi
# robutt-sim ends with the recording (bounded: 60 s more)
n=0
while kill -0 "$SIM_PID" 2>/dev/null; do
    n=$((n + 1)); [ "$n" -gt 600 ] && { kill -TERM "$SIM_PID"; ok=99; break; }
    sleep 0.1
done
wait "$SIM_PID"; echo $? > "$RESULTS/sim.rc"
echo "$(now) robutt-sim ended" >> "$EV"
stop_job "$DRIVES_PID"
stop_job "$CAPTURE_PID"
cp $T/bus.log $T/sim.out $T/sim.err $T/drives.err "$RESULTS/" 2>/dev/null
cp $T/flash.bin "$RESULTS/flash.bin" 2>/dev/null
mkdir -p "$RESULTS/out" && cp $T/out/*.xml "$RESULTS/out/" 2>/dev/null
phase download "$ok"
rbvm_finish 0
