#!/usr/bin/env python3
"""run_vm.py - boot Debian's kernel in qemu-system-x86_64 (TCG) with the
Robutt initramfs, run one guest script as PID 1, and return its exit code.

The host's / is shared read-only (the guest writes to a tmpfs overlay); the
results folder is shared read-write and receives the guest's exit code
(file `rc`) and whatever the script writes. Every wait is bounded:

  --boot-timeout  the guest must print "RBVM: guest ready" by then, or the
                  run fails with "guest did not start" (and the console tail);
  --timeout       qemu is killed after this many seconds in all.
  --icount N      the guest's clock from its instruction count (-icount
                  shift=N,sleep=off: 2**N ns an instruction, idle time
                  skipped), so that a busy host cannot make the guest's
                  deadlines late (docs/socketcan.md); both timeouts above
                  stay in host time.

Writes RESULTS/console.log (time-stamped serial console) and
RESULTS/vm-times.json (boot and total seconds). Standard library only.
"""
import argparse
import json
import os
import selectors
import subprocess
import sys
import time

ME = "tests/integration/run_vm.py"
READY = "RBVM: guest ready"


def err(line, msg):
    print(f"{ME}:{line}: error: {msg}", file=sys.stderr)


def qemu_command(a):
    append = " ".join([
        "console=ttyS0", "quiet", "panic=-1",
        f"rbvm.script={a.script}", f"rbvm.results={a.results}",
        f"rbvm.kmods={a.kmods}",
    ] + ([f"rbvm.arg={a.arg}"] if a.arg else []))
    return [
        a.qemu, "-M", "pc", "-accel", "tcg", "-cpu", a.cpu, "-smp", "1",
    ] + (["-icount", f"shift={a.icount},sleep=off"] if a.icount is not None else []) + [
        "-m", a.mem, "-nodefaults", "-no-user-config", "-display", "none",
        "-serial", "stdio", "-no-reboot",
        "-kernel", a.kernel, "-initrd", a.initrd, "-append", append,
        "-fsdev", "local,id=root,path=/,security_model=none,readonly=on,multidevs=remap",
        "-device", "virtio-9p-pci,fsdev=root,mount_tag=hostroot",
        "-fsdev", f"local,id=res,path={a.results},security_model=none,multidevs=remap",
        "-device", "virtio-9p-pci,fsdev=res,mount_tag=results",
    ]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--kernel", required=True)
    p.add_argument("--initrd", required=True)
    p.add_argument("--kmods", required=True, help="unpacked lib/modules/KVER")
    p.add_argument("--results", required=True, help="writable folder shared with the guest")
    p.add_argument("--script", required=True, help="guest script (absolute host path)")
    p.add_argument("--arg", default="", help="passed to the guest as $RBVM_ARG")
    p.add_argument("--qemu", default="qemu-system-x86_64")
    p.add_argument("--mem", default="512M")
    p.add_argument("--cpu", default="max", help="qemu -cpu model")
    p.add_argument("--icount", type=int, default=None,
                   help="guest time from the instruction count: 2**N ns an instruction")
    p.add_argument("--nice", type=int, default=0, help="negative: raise qemu's priority (root only)")
    p.add_argument("--boot-timeout", type=float, default=60.0)
    p.add_argument("--timeout", type=float, default=240.0)
    p.add_argument("--quiet", action="store_true", help="do not echo the console")
    a = p.parse_args()
    for k in ("kernel", "initrd", "kmods", "results", "script"):
        setattr(a, k, os.path.abspath(getattr(a, k)))
    for k in ("kernel", "initrd", "kmods", "script"):
        if not os.path.exists(getattr(a, k)):
            err(sys._getframe().f_lineno, f"--{k} {getattr(a, k)} does not exist")
            return 2
    os.makedirs(a.results, exist_ok=True)
    for stale in ("rc", "vm-times.json"):
        try:
            os.unlink(os.path.join(a.results, stale))
        except FileNotFoundError:
            pass

    t0 = time.monotonic()
    try:
        # a higher priority for qemu (root only) keeps the guest's clock-driven
        # CANopen traffic steadier when the host is busy
        nice = a.nice if a.nice < 0 and os.geteuid() == 0 else 0
        proc = subprocess.Popen(qemu_command(a), stdin=subprocess.DEVNULL,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                preexec_fn=(lambda: os.nice(nice)) if nice else None)
    except OSError as e:
        err(sys._getframe().f_lineno, f"cannot start {a.qemu}: {e}")
        return 2
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    boot_s = None
    why = None
    tail = []
    buf = b""
    with open(os.path.join(a.results, "console.log"), "w", encoding="utf-8") as log:
        while True:
            now = time.monotonic() - t0
            if boot_s is None and now > a.boot_timeout:
                why = f"guest did not start within {a.boot_timeout:.0f} s (no '{READY}')"
                break
            if now > a.timeout:
                why = f"guest still running after {a.timeout:.0f} s: killed"
                break
            if not sel.select(timeout=0.5):
                if proc.poll() is not None:
                    break
                continue
            chunk = os.read(proc.stdout.fileno(), 65536)
            if not chunk:
                break
            buf += chunk
            *lines, buf = buf.split(b"\n")
            for raw in lines:
                line = raw.decode("utf-8", "replace").rstrip("\r")
                stamp = f"[{time.monotonic() - t0:7.2f}] {line}"
                log.write(stamp + "\n")
                tail = (tail + [stamp])[-25:]
                if not a.quiet:
                    print(stamp, flush=True)
                if boot_s is None and READY in line:
                    boot_s = time.monotonic() - t0
        if why:
            proc.kill()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)
    total_s = time.monotonic() - t0
    times = {"boot_s": round(boot_s, 2) if boot_s is not None else None,
             "total_s": round(total_s, 2), "qemu_exit": proc.returncode}
    with open(os.path.join(a.results, "vm-times.json"), "w", encoding="utf-8") as f:
        json.dump(times, f)
    print(f"run_vm: guest boot {times['boot_s']} s, total {times['total_s']} s, "
          f"qemu exit {proc.returncode}")
    if why is None and boot_s is None:
        why = f"guest did not start: qemu exited ({proc.returncode}) before '{READY}'"
    if why is None and not os.path.exists(os.path.join(a.results, "rc")):
        why = "guest stopped without writing its exit code (crash or panic)"
    if why:
        if a.quiet:
            print("\n".join(tail), file=sys.stderr)
        err(sys._getframe().f_lineno, why)
        return 3
    with open(os.path.join(a.results, "rc"), encoding="utf-8") as f:
        text = f.read().strip()
    try:
        return int(text)
    except ValueError:
        err(sys._getframe().f_lineno, f"guest wrote a bad exit code {text!r}")
        return 3


if __name__ == "__main__":
    sys.exit(main())
