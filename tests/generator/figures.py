"""Figures of the knowledge compiler (run by `make bench-generator`, part of
`make bench`; figures, not tests - nothing here passes or fails on time):

  * compile time of the default base (goal < 1 s): `robutt-gen build`
    wall time including the interpreter start, and the in-process time
    of the stages (parse .. render .. write), median of 5;
  * the same for a synthetic 2,000-rule base (goal < 10 s);
  * table bytes of the default base, as `build --report` gives them.

Usage: figures.py [KB_DIR]   (default knowledge/marmot)
"""
from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import genlib  # noqa: E402
from robutt_gen import compile as lower_mod, pipeline  # noqa: E402
from robutt_gen.diag import Diagnostics  # noqa: E402

RUNS = 5


def in_process(kb_dir: Path, out: Path) -> float:
    times = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        pipeline.build(kb_dir, out, Diagnostics())
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def wall(kb_dir: Path, out: Path) -> float:
    times = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        res = genlib.robutt_gen("build", kb_dir, "-o", out)
        times.append(time.perf_counter() - t0)
        if res.returncode != 0:
            raise SystemExit(res.stderr)
    return statistics.median(times)


def main(argv) -> int:
    kb_dir = Path(argv[1]) if len(argv) > 1 else genlib.MARMOT
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        big = genlib.synthetic_base(tmp, 2000)
        rows = []
        for label, d in ((f"default base ({kb_dir.name})", kb_dir), ("synthetic 2,000 rules", big)):
            kb, robot, fp = pipeline.load(d, Diagnostics())
            n = sum(len(b.rules) for b in kb.behaviours)
            rows.append((label, n, in_process(d, tmp / "o1"), wall(d, tmp / "o2")))
        print("robutt-gen compile time (median of %d):" % RUNS)
        print(f"  {'base':<30} {'rules':>6} {'stages [ms]':>12} {'command [ms]':>13}")
        for label, n, t_in, t_wall in rows:
            print(f"  {label:<30} {n:>6} {t_in * 1000:>12.1f} {t_wall * 1000:>13.1f}")
        kb, robot, fp = pipeline.load(kb_dir, Diagnostics())
        _files, tables = pipeline.render_all(kb, robot, fp)
        tb = lower_mod.table_bytes(tables)
        print(f"table bytes of {kb_dir.name} (as in build --report):")
        for k in sorted(tb):
            print(f"  {k:<12} {tb[k]:>7}")
        print(f"  {'total':<12} {sum(tb.values()):>7}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
