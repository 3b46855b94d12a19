"""run_cli.py - `robutt-sweep run`, `compare` and `report` (cli.py adds them)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .cli_families import plan_families
from .params import FamilyError
from .sim import build_sim, sim_blob
from .sweep import Plan, SweepError, check_complete, run_dask, run_pool

EXIT_INTERRUPTED = 130


def _positive(kind):
    def conv(v):
        try:
            x = kind(v)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{v}' is not a {kind.__name__}") from None
        if x <= 0:
            raise argparse.ArgumentTypeError(f"{v} must be > 0")
        return x
    return conv


def add_run_parsers(sub) -> None:
    from .cli import add_family_args
    p = sub.add_parser("run", help="sweep a knowledge base over a family's fields")
    p.add_argument("kb", type=Path, metavar="KB_DIR")
    add_family_args(p, several=True)
    p.add_argument("--count", type=_positive(int), default=100, help="fields per family (default 100)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=_positive(int), help="local worker processes (default: one per core)")
    g.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask cluster, tcp://HOST:PORT")
    p.add_argument("--pool", action="store_true", help="a plain process pool instead of Dask (for figures)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.add_argument("--time-limit", type=_positive(float), default=30.0, help="seconds per field (default 30)")
    p.add_argument("--batch", type=_positive(int), default=16, help="fields per task (default 16)")
    p.add_argument("--no-baseline", action="store_true", help="skip the VFH comparison planner")
    p.add_argument("--sim", type=Path, help="this robutt-sim instead of building one for KB_DIR")
    p.add_argument("--no-report", action="store_true", help="results only")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("compare", help="two sweeps of the same fields, paired (McNemar)")
    p.add_argument("dir_a", type=Path, metavar="DIR_A")
    p.add_argument("dir_b", type=Path, metavar="DIR_B")
    p.add_argument("--out", type=Path, help="folder for compare.md and compare.png (default DIR_B/compare)")
    p.set_defaults(func=cmd_compare)
    p = sub.add_parser("report", help="write DIR/report.md and report.html again")
    p.add_argument("out", type=Path, metavar="DIR")
    p.add_argument("--sim", type=Path, help="robutt-sim to run again the fields not reached: the worst fields' plots and pages, and the diagnosis")
    p.set_defaults(func=cmd_report)


def cmd_run(args) -> int:
    from .report import figure_line, write_report
    from .results import write_sweep
    fams = plan_families(args)
    if args.pool and args.scheduler:
        raise FamilyError("--pool and --scheduler exclude each other")
    if args.seed < 0:
        raise FamilyError(f"--seed {args.seed}: must be a whole number >= 0")
    if args.sim is None and not (args.kb / "kb.xml").is_file():
        raise FamilyError(f"{args.kb}: error: not a knowledge base folder (no kb.xml)")
    if args.sim is not None and not args.sim.is_file():
        raise FamilyError(f"{args.sim}: error: no such simulator")
    plan = Plan(fams, args.seed, ("kb",) if args.no_baseline else ("kb", "vfh"), args.time_limit, args.batch)
    try:
        sim = args.sim or build_sim(args.kb)
    except RuntimeError as e:
        raise FamilyError(str(e)) from None
    blob, digest = sim_blob(sim)
    args.out.mkdir(parents=True, exist_ok=True)
    partial = args.out / ".partial.csv"
    try:
        if args.pool:
            out = run_pool(plan, blob, digest, args.workers, args.quiet)
        else:
            out = run_dask(plan, blob, digest, args.workers, args.scheduler, partial, args.quiet)
    except KeyboardInterrupt:
        print("robutt-sweep: interrupted before any field finished", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SweepError as e:
        raise FamilyError(str(e)) from None
    if not out.interrupted:
        try:
            check_complete(plan, out)
        except SweepError as e:
            print(f"robutt-sweep: error: {e}", file=sys.stderr)
            return 1
    done = out.fields_done()
    meta = {"kb": str(args.kb), "seed": args.seed, "counts": [[f, n] for f, n, _ in fams],
            "params": {f: p for f, n, p in fams}, "family_order": [f for f, _, _ in fams],
            "planners": list(plan.planners), "workers": out.workers,
            "backend": "process pool" if args.pool else ("dask " + (args.scheduler or "LocalCluster")),
            "elapsed_s": round(out.elapsed_s, 3), "fields_per_s": round(done / out.elapsed_s, 2) if out.elapsed_s else 0,
            "rows_done": done, "rows_planned": plan.total(), "interrupted": out.interrupted,
            "sim_sha256": digest, "time_limit_s": args.time_limit, "batch": args.batch}
    write_sweep(args.out, out.rows, plan.planners, meta["family_order"], meta)
    partial.unlink(missing_ok=True)
    if not args.no_report:
        write_report(args.out, sim)
    if out.interrupted:
        print(f"robutt-sweep: interrupted: kept the {done} of {plan.total()} fields done in {args.out}/",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    print(figure_line(args.out))
    return 0


def cmd_compare(args) -> int:
    from .compare import compare
    print(compare(args.dir_a, args.dir_b, args.out or args.dir_b / "compare"), end="")
    return 0


def cmd_report(args) -> int:
    from .report import write_report
    if not (args.out / "sweep.json").is_file():
        raise FamilyError(f"{args.out}: error: not a sweep folder (no sweep.json)")
    print(write_report(args.out, args.sim))
    return 0
