#!/usr/bin/env python3
"""icount.py - instructions per inference step on the Cortex-M4 under QEMU.

Runs icount-m4.elf with one guest instruction per translation block and
no block chaining (`-singlestep -d exec,nochain`), so QEMU logs every
executed instruction with the name of its function. The count of one step
is the number of log lines between the bench_mark_begin and bench_mark_end
lines of a case, minus the same count for an empty marker pair (the call
set-up). Deterministic: instructions, not cycles. The time estimate turns
instructions into cycles with stated CPI assumptions. With --map (the board
image's linker map, make firmware), the image's flash and RAM (stack
included) are printed beside: the headline is the figure of the product.
"""
from __future__ import annotations

import argparse
import collections
import re
import shlex
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fw_size import parse_map  # noqa: E402

CASES = ["target alone", "target + 5 obstacles", "target + 9 obstacles", "target + 50 obstacles"]
MHZ = 168
# Cortex-M4 at 168 MHz from flash with 5 wait states behind ST's ART
# accelerator (prefetch + 1 KiB I-cache): this loop-heavy integer code runs
# mostly from the cache. CPI 1.25 is a typical figure for such code (loads
# and taken branches cost 2-3 cycles, ALU and MUL 1); 1.0 is the floor and
# 1.6 allows for cache misses and the 2..12-cycle UDIV/SDIV.
CPI = (1.0, 1.25, 1.6)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--qemu", required=True, help="qemu-system-arm command with machine options")
    ap.add_argument("--elf", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--top", type=int, default=4, help="functions listed per case")
    ap.add_argument("--map", type=Path, help="the board image's linker map: its flash and RAM beside")
    a = ap.parse_args(argv)
    cmd = shlex.split(a.qemu) + ["-kernel", a.elf, "-singlestep", "-d", "exec,nochain", "-D", a.log]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if run.returncode != 0:
        print(f"{a.elf}:1: error: QEMU run failed with status {run.returncode}", file=sys.stderr)
        return 1
    results = [l for l in run.stdout.splitlines() if l.startswith("case ")]
    rx = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S+)")
    windows = []  # (count, per-function counter)
    inside = None
    with open(a.log, errors="replace") as f:
        for line in f:
            m = rx.match(line)
            if not m:
                continue
            fn = m.group(2)
            if fn == "bench_mark_begin":
                inside = (0, collections.Counter())
                continue
            if fn == "bench_mark_end":
                if inside is not None:
                    windows.append(inside)
                inside = None
                continue
            if inside is not None:
                inside = (inside[0] + 1, inside[1])
                inside[1][fn] += 1
    want = 2 + 3 * len(CASES)  # calibration, engine steps, motion chain envelope on / off, one bind
    if len(windows) != want:
        print(f"{a.log}:1: error: found {len(windows)} marker windows, want {want}", file=sys.stderr)
        return 1
    base = windows[0][0]
    steps = [windows[i + 1][0] - base for i in range(len(CASES))]
    print(f"Robutt on the Cortex-M4: instructions per rb_engine_step (QEMU mps2-an386, -Os as the board "
          f"image, exec-log count minus {base} for the marker call)")
    print(f"  {'case':<24}{'instructions':>13}   time at {MHZ} MHz, CPI {CPI[1]} ({CPI[0]} - {CPI[2]})")
    for name, n in zip(CASES, steps):
        t = [n * c / MHZ for c in CPI]
        print(f"  {name:<24}{n:>13,}   {t[1]:6.1f} us ({t[0]:.1f} - {t[2]:.1f})")
    print(f"  cycle model: cycles = instructions x CPI, from flash with 5 wait states behind ST's ART "
          f"accelerator; CPI {CPI[1]} typical for this loop-heavy integer code, {CPI[0]} the floor, {CPI[2]} "
          f"with cache misses and divisions")
    if a.map is not None:
        if not a.map.is_file():
            print(f"{a.map}:1: error: no map file: run `make firmware` first", file=sys.stderr)
            return 1
        flash, ram = parse_map(a.map)
        tf, tr = sum(flash.values()), sum(ram.values())
        print(f"  image {a.map.with_suffix('.elf')}: flash {tf:,} of 65,536 B ({100 * tf / 65536:.1f} %), "
              f"RAM {tr:,} of 8,192 B ({100 * tr / 8192:.1f} %) with the {ram.get('stack (reserved)', 0):,} B "
              f"stack, no heap (make size: by component)")
    print("Where the instructions go (the most-run functions of each case):")
    for i, name in enumerate(CASES):
        top = windows[i + 1][1].most_common(a.top)
        print(f"  {name:<24}" + ", ".join(f"{fn} {c}" for fn, c in top))
    for r in results:
        print(f"  output: {r}")
    print("The safety envelope (rb_envelope_command + rb_envelope_output): the motion chain of the step "
          "with it on minus with it off, from the same state")
    print(f"  {'case':<24}{'on':>8}{'off':>8}{'envelope':>10}   of the inference step")
    for i, name in enumerate(CASES):
        on = windows[1 + len(CASES) + 2 * i][0] - base
        off = windows[2 + len(CASES) + 2 * i][0] - base
        step = windows[i + 1][0] - base
        print(f"  {name:<24}{on:>8}{off:>8}{on - off:>10}   {100.0 * (on - off) / step:5.1f} %")
    for r in run.stdout.splitlines():
        if r.startswith("motion "):
            print(f"  chain: {r}")
    bind = windows[1 + 3 * len(CASES)][0] - base
    info = next((r for r in run.stdout.splitlines() if r.startswith("bind ")), "bind ?")
    print(f"rb_kb_bind of the default knowledge image ({info}): {bind} instructions, "
          f"{bind * CPI[1] / MHZ / 1000:.2f} ms at {MHZ} MHz for CPI {CPI[1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
