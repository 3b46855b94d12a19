# prelude.sh - sourced first by every guest script (which runs as PID 1).
# Sets up the guest's user space on the host's shared root: PATH, the
# unpacked kernel's modules (so that the kernel's autoload can run busybox
# modprobe), /run, lo, and vcan0. Defines rbvm_finish RC, which writes the
# exit code to the results share, syncs and powers off at once.
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
export HOME=/root LANG=C.UTF-8 PYTHONDONTWRITEBYTECODE=1
RESULTS=${RBVM_RESULTS:?stage 1 did not export RBVM_RESULTS}

rbvm_finish() {
    echo "$1" > "$RESULTS/rc"
    sync
    echo "RBVM: guest done rc=$1 uptime $(cut -d' ' -f1 /proc/uptime)"
    echo o > /proc/sysrq-trigger
    sleep 30   # power-off is asynchronous; never fall out of PID 1
}

mkdir -p /lib/modules && ln -sfn "$RBVM_KMODS" "/lib/modules/$(uname -r)"
[ -x /sbin/modprobe ] || ln -sf /bin/busybox /sbin/modprobe
mount -t tmpfs tmpfs /run 2>/dev/null
# Scratch space lives under /run, never over /tmp: the project itself may
# be checked out under /tmp, and a tmpfs there would hide it from the guest.
export RBVM_TMP=/run/rbvm TMPDIR=/run/rbvm
mkdir -p "$RBVM_TMP"
ip link set lo up
if ! { ip link add dev vcan0 type vcan && ip link set up vcan0; }; then
    echo "RBVM: cannot create vcan0"
    rbvm_finish 90
fi
# Softirqs, here every CAN frame's delivery to the sockets, run in
# ksoftirqd whenever it is runnable (this 6.1 kernel defers them to it
# then), and ksoftirqd is an ordinary task: a real-time process that
# computes for a while (the upload client preparing a transfer, at FIFO 30)
# held every frame back for as long, and the master saw all three drives
# fall silent for 50 ms (test-download-vcan, CI of 8e95faf). So ksoftirqd
# runs above every real-time process of the suites (candump's 60 is the
# highest), as interrupt threads do on a real-time system. Measured with
# fixtures/delivery_probe.py: 340 ms late behind 300 ms of computing at
# FIFO 30 before (when a burst had woken ksoftirqd), 0.1 ms after.
KSOFTIRQD=
for p in /proc/[0-9]*; do
    case "$(cat "$p/comm" 2>/dev/null)" in
    ksoftirqd/*) KSOFTIRQD="$KSOFTIRQD ${p#/proc/}" ;;
    esac
done
[ -n "$KSOFTIRQD" ] || { echo "RBVM: no ksoftirqd found"; rbvm_finish 91; }
: > "$RESULTS/ksoftirqd"
for pid in $KSOFTIRQD; do
    chrt -f -p 80 "$pid" > /dev/null || { echo "RBVM: cannot raise ksoftirqd (pid $pid)"; rbvm_finish 91; }
    chrt -p "$pid" | tr '\n' ' ' >> "$RESULTS/ksoftirqd"
    echo >> "$RESULTS/ksoftirqd"
done
echo "RBVM: guest ready uptime $(cut -d' ' -f1 /proc/uptime)"
