#!/bin/sh
# vm-kernel.sh CACHE_DIR - make sure Debian's current amd64 kernel is unpacked
# (never installed) in CACHE_DIR/kernel, with a modules.dep that busybox
# modprobe can read. Prints the kernel release (e.g. 6.1.0-58-amd64).
#
# The ABI package name changes with every security update, so it is looked
# up at run time: `apt-cache depends linux-image-amd64`. A cache holding that
# exact package is reused; an older one is replaced.
set -eu
me=tests/integration/vm-kernel.sh
CACHE=${1:?usage: vm-kernel.sh CACHE_DIR}
mkdir -p "$CACHE"
CACHE=$(cd "$CACHE" && pwd)

lookup() {
    apt-cache depends linux-image-amd64 2>/dev/null |
        awk '/Depends: linux-image-[0-9]/ { print $2; exit }'
}
pkg=$(lookup || true)
if [ -z "$pkg" ] && [ "$(id -u)" = 0 ]; then
    apt-get update -q >/dev/null 2>&1 || true
    pkg=$(lookup || true)
fi
if [ -z "$pkg" ]; then
    # No apt lists (offline, not root): reuse what the cache holds, if anything.
    if [ -f "$CACHE/kernel.pkg" ]; then
        pkg=$(cat "$CACHE/kernel.pkg")
        echo "$me:${LINENO:-0}: warning: apt-cache cannot name linux-image-amd64's ABI package; reusing cached $pkg" >&2
    else
        echo "$me:${LINENO:-0}: error: apt-cache cannot name the package behind linux-image-amd64 (run apt-get update as root)" >&2
        exit 1
    fi
fi

if [ "$(cat "$CACHE/kernel.pkg" 2>/dev/null || true)" != "$pkg" ] || \
   ! ls "$CACHE"/kernel/boot/vmlinuz-* >/dev/null 2>&1; then
    echo "vm-kernel: fetching $pkg" >&2
    rm -rf "$CACHE/kernel" "$CACHE/kernel.pkg" "$CACHE/dl"
    mkdir -p "$CACHE/dl"
    # apt-get download as root warns that the download is unsandboxed: harmless.
    if ! (cd "$CACHE/dl" && apt-get download -q "$pkg" >/dev/null 2>"$CACHE/dl/apt.err"); then
        cat "$CACHE/dl/apt.err" >&2
        echo "$me:${LINENO:-0}: error: apt-get download $pkg failed" >&2
        exit 1
    fi
    dpkg -x "$CACHE"/dl/*.deb "$CACHE/kernel.tmp"
    mv "$CACHE/kernel.tmp" "$CACHE/kernel"
    rm -rf "$CACHE/dl"
    echo "$pkg" > "$CACHE/kernel.pkg"
fi

kver=$(ls "$CACHE/kernel/lib/modules" | head -n 1)
[ -n "$kver" ] || { echo "$me:${LINENO:-0}: error: no modules in $CACHE/kernel" >&2; exit 1; }
# Debian runs depmod in postinst, which dpkg -x skips; the host has no kmod.
[ -s "$CACHE/kernel/lib/modules/$kver/modules.dep" ] || \
    busybox depmod -b "$CACHE/kernel" "$kver"
echo "$kver"
