#!/bin/sh
# vm-initramfs.sh KDIR KVER OUT - build the guest's initramfs: busybox-static,
# the virtio/9p/overlay modules that mount the host's root, and can, can-raw,
# vcan (with their dependencies, ordered from the kernel's modules.dep).
#
# Stage 1 (the init below) mounts the host's / read-only over virtio-9p
# (tag hostroot), a tmpfs overlay on top so that the guest can write, the
# writable results share (tag results) at the path given by rbvm.results=,
# then switch_roots and runs rbvm.script= as PID 1.
set -eu
me=tests/integration/vm-initramfs.sh
KDIR=${1:?usage: vm-initramfs.sh KDIR KVER OUT}
KVER=${2:?usage: vm-initramfs.sh KDIR KVER OUT}
OUT=${3:?usage: vm-initramfs.sh KDIR KVER OUT}
MODDIR=$KDIR/lib/modules/$KVER
BUSYBOX=/bin/busybox
[ -x "$BUSYBOX" ] && "$BUSYBOX" --list | grep -qx switch_root || {
    echo "$me:${LINENO:-0}: error: $BUSYBOX is not busybox-static with switch_root (apt-get install busybox-static)" >&2
    exit 1
}
[ -s "$MODDIR/modules.dep" ] || { echo "$me:${LINENO:-0}: error: no $MODDIR/modules.dep (run vm-kernel.sh first)" >&2; exit 1; }

WANT="virtio_pci 9pnet_virtio 9p overlay can can-raw vcan"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT INT TERM

# Dependency order: depth-first over modules.dep, each module after its deps.
order=$(awk -v want="$WANT" '
    function base(p) { sub(/.*\//, "", p); sub(/\.ko.*$/, "", p); return p }
    function visit(m, depth,   n, i, d) {
        if (m in done) return
        if (depth > 32) { print "dependency loop at " m > "/dev/stderr"; exit 1 }
        if (!(m in path)) { print "module " m " not in modules.dep" > "/dev/stderr"; exit 1 }
        n = split(deps[m], d, " ")
        for (i = n; i >= 1; i--) visit(base(d[i]), depth + 1)
        done[m] = 1; print path[m]
    }
    { k = $1; sub(/:$/, "", k); m = base(k); path[m] = k; $1 = ""; deps[m] = $0 }
    END { n = split(want, w, " "); for (i = 1; i <= n; i++) visit(w[i], 0) }
' "$MODDIR/modules.dep")

mkdir -p "$WORK/bin" "$WORK/mod" "$WORK/proc" "$WORK/sys" "$WORK/dev" \
         "$WORK/lower" "$WORK/upper" "$WORK/newroot"
cp "$BUSYBOX" "$WORK/bin/busybox"
ln -s busybox "$WORK/bin/sh"
i=0
for rel in $order; do
    i=$((i + 1))
    cp "$MODDIR/$rel" "$WORK/mod/$(printf %02d $i)-$(basename "$rel")"
done

cat > "$WORK/init" <<'INIT'
#!/bin/sh
# Robutt VM stage 1. Every failure powers off at once: the host runner then
# reports "guest did not start" instead of waiting for a timeout.
export PATH=/bin
bb=busybox
$bb mount -t proc proc /proc
$bb mount -t sysfs sysfs /sys
$bb mount -t devtmpfs devtmpfs /dev
exec </dev/console >/dev/console 2>&1
die() { echo "RBVM: stage1 error: $*"; $bb poweroff -f; }
echo "RBVM: stage1 up $($bb cut -d' ' -f1 /proc/uptime)"
for f in /mod/*.ko; do $bb insmod "$f" || die "insmod $f failed"; done
SCRIPT=; RESULTS=; MSIZE=262144
for a in $($bb cat /proc/cmdline); do
    case "$a" in
        rbvm.script=*) SCRIPT=${a#rbvm.script=} ;;
        rbvm.results=*) RESULTS=${a#rbvm.results=} ;;
        rbvm.kmods=*) export RBVM_KMODS=${a#rbvm.kmods=} ;;
        rbvm.arg=*) export RBVM_ARG=${a#rbvm.arg=} ;;
    esac
done
[ -n "$SCRIPT" ] || die "no rbvm.script= on the kernel command line"
[ -n "$RESULTS" ] || die "no rbvm.results= on the kernel command line"
$bb mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=$MSIZE,cache=loose hostroot /lower ||
    die "9p mount of the host root failed"
$bb mount -t tmpfs -o size=256m tmpfs /upper
$bb mkdir -p /upper/u /upper/w
$bb mount -t overlay overlay -o lowerdir=/lower,upperdir=/upper/u,workdir=/upper/w /newroot ||
    die "overlay mount failed"
$bb mkdir -p "/newroot$RESULTS"
$bb mount -t 9p -o trans=virtio,version=9p2000.L,msize=$MSIZE,cache=none results "/newroot$RESULTS" ||
    die "9p mount of the results share failed"
export RBVM_RESULTS=$RESULTS
$bb mount --move /proc /newroot/proc
$bb mount --move /sys /newroot/sys
$bb mount --move /dev /newroot/dev
[ -e "/newroot$SCRIPT" ] || die "guest script $SCRIPT not found on the host root"
exec $bb switch_root /newroot /bin/sh "$SCRIPT"
INIT
chmod +x "$WORK/init"
mkdir -p "$(dirname "$OUT")"
OUT=$(cd "$(dirname "$OUT")" && pwd)/$(basename "$OUT")
(cd "$WORK" && find . | "$BUSYBOX" cpio -o -H newc 2>/dev/null | gzip -1 > "$OUT.tmp")
mv "$OUT.tmp" "$OUT"
echo "vm-initramfs: wrote $OUT ($(du -k "$OUT" | cut -f1) KiB, modules: $(echo $order | wc -w))" >&2
