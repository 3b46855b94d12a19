#!/usr/bin/env python3
"""fw_size.py - flash and RAM of the firmware image by component, and the
worst stack path, for `make size`.

Sizes come from the linker map (only input sections that survived
--gc-sections are listed under "Linker script and memory map"), so they
are what is really in the image. Flash = .isr_vector + .text + .rodata +
.ARM.exidx + the load image of .data; RAM = .data + .bss + the reserved
.stack section.

The stack figure is the deepest call chain from the reset handler plus the
deepest interrupt handler on top (with the 32-byte exception frame per
level), from GCC's -fcallgraph-info=su (.ci files: call graph with each
function's frame size). Indirect calls are the CAN port callbacks
(rb_can_port_t): from the CANopen master they reach the app's tap
functions, from the tap the bxCAN driver's. Static frames only: a
`dynamic` frame is reported as a failure of the analysis.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

COMPONENTS = [
    ("runtime", re.compile(r"/obj/(core/rb_(engine|fuzzify|program|defuzz|envlink|envelope|kin|trig)\w*|app/\w+)\.o$")),
    ("knowledge tables", re.compile(r"/obj/kb/\w+\.o$")),
    ("knowledge binding", re.compile(r"/obj/core/rb_kb_image\.o$")),  # rb_kb_bind (docs/knowledge-image.md)
    ("CANopen", re.compile(r"/obj/core/rb_co_\w+\.o$")),
    ("board code", re.compile(r"/obj/board/\w+\.o$")),
    ("libc/libgcc", re.compile(r"\.a\(|lib(gcc|c_nano|c)\.a")),
]
FLASH_OUT = {".isr_vector", ".text", ".ARM.exidx"}
RAM_OUT = {".bss", ".stack"}


def err(path: str, msg: str) -> None:
    print(f"{path}:1: error: {msg}", file=sys.stderr)


def component(obj: str) -> str:
    for name, rx in COMPONENTS:
        if rx.search(obj):
            return name
    return "other"


def parse_map(path: Path) -> tuple[dict, dict]:
    """Return ({component: flash bytes}, {component: ram bytes})."""
    text = path.read_text(errors="replace").splitlines()
    try:
        start = next(i for i, l in enumerate(text) if l.startswith("Linker script and memory map"))
    except StopIteration:
        raise SystemExit(err(str(path), "no memory map in this file") or 2)
    flash: dict[str, int] = {}
    ram: dict[str, int] = {}
    out_sec = None
    pending = None  # input section name whose numbers are on the next line
    rx_out = re.compile(r"^(\.[\w.]+)\s+0x[0-9a-f]+\s+0x([0-9a-f]+)")
    rx_in = re.compile(r"^ (\.[\w.]+|COMMON|\*fill\*)\s*(0x[0-9a-f]+)?\s*(0x[0-9a-f]+)?\s*(\S.*)?$")
    rx_nums = re.compile(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
    for line in text[start + 1:]:
        m = rx_out.match(line)
        if m or (line.startswith(".") and not line.startswith(" ")):
            out_sec = line.split()[0]
            pending = None
            if out_sec == ".stack" and m:
                ram["stack (reserved)"] = int(m.group(2), 16)
            continue
        if out_sec in FLASH_OUT and re.match(r"^\s+0x[0-9a-f]+\s+0x4\s+LONG", line):
            flash["board code"] = flash.get("board code", 0) + 4  # initial stack pointer word
            continue
        if out_sec is None or out_sec.startswith(".debug") or out_sec in (".comment", ".ARM.attributes"):
            continue
        obj = size = None
        m = rx_in.match(line)
        if m and m.group(1) != "*fill*":
            if m.group(3) and m.group(4):
                size, obj = int(m.group(3), 16), m.group(4)
            else:
                pending = m.group(1)
                continue
        elif pending:
            m2 = rx_nums.match(line)
            pending = None
            if m2:
                size, obj = int(m2.group(2), 16), m2.group(3)
        elif m and m.group(1) == "*fill*" and m.group(3):
            size, obj = int(m.group(3), 16), "(alignment)"
        if size is None or size == 0 or obj is None or out_sec == ".stack":
            continue
        comp = component(obj) if obj != "(alignment)" else "alignment"
        if out_sec in FLASH_OUT:
            flash[comp] = flash.get(comp, 0) + size
        elif out_sec == ".data":
            flash[comp] = flash.get(comp, 0) + size
            ram[comp] = ram.get(comp, 0) + size
        elif out_sec in RAM_OUT:
            ram[comp] = ram.get(comp, 0) + size
    return flash, ram


def split_app(ram: dict, sizes_obj: Path | None, nm: str) -> None:
    """Move the parts of the board's static rb_app_t to their components."""
    if sizes_obj is None or not sizes_obj.is_file():
        return
    import subprocess
    out = subprocess.run([nm, "-S", str(sizes_obj)], capture_output=True, text=True, check=True).stdout
    size = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 4 and f[3].startswith("rb_size_"):
            size[f[3][8:]] = int(f[1], 16)
    need = {"app", "envlink", "engine", "kin", "canopen"}
    if not need <= size.keys() or ram.get("board code", 0) < size["app"]:
        return
    ram["board code"] -= size["app"]
    ram["CANopen"] = ram.get("CANopen", 0) + size["canopen"]
    ram["runtime"] = ram.get("runtime", 0) + size["app"] - size["canopen"]


def parse_ci(ci_dir: Path):
    """Nodes {(file, name): frame}, edges {(file, name): [callee names]}."""
    frames: dict[tuple[str, str], int] = {}
    calls: dict[tuple[str, str], list[str]] = {}
    dynamic: list[str] = []
    rx_node = re.compile(r'node: \{ title: "([^"]+)" label: "[^\\]*\\n[^\\]*\\n(\d+) bytes \((\w+)')
    rx_edge = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for ci in sorted(ci_dir.rglob("*.ci")):
        f = str(ci)
        for line in ci.read_text(errors="replace").splitlines():
            m = rx_node.search(line)
            if m:
                frames[(f, m.group(1))] = int(m.group(2))
                if m.group(3) != "static":
                    dynamic.append(m.group(1))
                continue
            m = rx_edge.search(line)
            if m:
                calls.setdefault((f, m.group(1)), []).append(m.group(2))
    return frames, calls, dynamic


def worst_stack(frames, calls, root: str, indirect: dict[str, list[str]]):
    by_name: dict[str, list[tuple[str, str]]] = {}
    for key in frames:
        by_name.setdefault(key[1], []).append(key)

    def resolve(caller: tuple[str, str], name: str):
        if name == "__indirect_call":
            group = indirect["tap"] if not caller[1].startswith("tap_") else indirect["driver"]
            return [k for n in group for k in by_name.get(n, [])]
        same = [k for k in by_name.get(name, []) if k[0] == caller[0]]
        return same or by_name.get(name, [])

    memo: dict[tuple[str, str], tuple[int, list[str]]] = {}
    visiting: set[tuple[str, str]] = set()

    def depth(key):  # iterative bound: the graph has no recursion (checked)
        if key in memo:
            return memo[key]
        if key in visiting:
            raise SystemExit(err(key[0], f"recursion through {key[1]}") or 2)
        visiting.add(key)
        best, path = 0, []
        for callee in calls.get(key, []):
            for k in resolve(key, callee):
                d, p = depth(k)
                if d > best:
                    best, path = d, p
        visiting.discard(key)
        memo[key] = (frames.get(key, 0) + best, [key[1]] + path)
        return memo[key]

    roots = by_name.get(root, [])
    if not roots:
        return 0, []
    return max((depth(k) for k in roots), key=lambda t: t[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", required=True, type=Path)
    ap.add_argument("--ci-dir", required=True, type=Path)
    ap.add_argument("--flash-budget", type=int, default=32768)
    ap.add_argument("--ram-budget", type=int, default=8192)
    ap.add_argument("--sizes-obj", type=Path, help="ram_sizes.o: struct sizes on the target")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    a = ap.parse_args(argv)
    if not a.map.is_file():
        err(str(a.map), "no map file: run `make firmware` first")
        return 2
    flash, ram = parse_map(a.map)
    split_app(ram, a.sizes_obj, a.nm)
    order = [c for c, _ in COMPONENTS] + ["other", "alignment", "stack (reserved)"]
    tf, tr = sum(flash.values()), sum(ram.values())
    print(f"Robutt firmware {a.map.with_suffix('.elf')} (STM32F4, Cortex-M4, -Os)")
    print(f"  {'component':<20}{'flash [B]':>10}{'RAM [B]':>10}")
    for c in order:
        if c in flash or c in ram:
            print(f"  {c:<20}{flash.get(c, 0):>10}{ram.get(c, 0):>10}")
    print(f"  {'total':<20}{tf:>10}{tr:>10}")
    print(f"  budget: flash {tf} / {a.flash_budget} B ({100 * tf / a.flash_budget:.1f} %),"
          f" RAM {tr} / {a.ram_budget} B ({100 * tr / a.ram_budget:.1f} %)"
          f"{'' if tf <= a.flash_budget and tr <= a.ram_budget else '  OVER BUDGET'}")

    frames, calls, dynamic = parse_ci(a.ci_dir)
    if not frames:
        err(str(a.ci_dir), "no .ci call-graph files (built without -fcallgraph-info=su?)")
        return 2
    indirect = {
        "tap": ["tap_recv", "tap_send", "tap_bus_state", "tap_recover"],
        "driver": ["rb_bxcan_recv", "rb_bxcan_send", "rb_bxcan_bus_state", "rb_bxcan_recover"],
    }
    main_d, main_p = worst_stack(frames, calls, "rb_reset_handler", indirect)
    isrs = [worst_stack(frames, calls, n, indirect) for n in
            ("rb_can1_rx0_handler", "rb_can1_rx1_handler", "rb_systick_handler")]
    isr_d, isr_p = max(isrs, key=lambda t: t[0])
    # CAN RX (priority 0x40) can preempt SysTick (0x80): two nested levels.
    sys_d = min((d for d, _ in isrs[2:]), default=0)
    total = main_d + 32 + isr_d + 32 + sys_d
    print(f"  worst stack: main path {main_d} B: {' > '.join(main_p)}")
    print(f"               interrupt {isr_d} B: {' > '.join(isr_p)}")
    print(f"               main + CAN ISR + SysTick ISR + 2 x 32 B exception frames = {total} B"
          f" (reserved {ram.get('stack (reserved)', 0)} B)")
    if dynamic:
        print(f"  note: dynamic frames in {', '.join(sorted(set(dynamic)))}: figure is a lower bound")
    return 0


if __name__ == "__main__":
    sys.exit(main())
