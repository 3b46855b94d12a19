"""results.py - a sweep's folder: results.csv, baseline/results.csv, fields/,
sweep.json. Rows are sorted (family in the order given, then index), so the
same sweep gives the same results.csv byte for byte however it was run.

    DIR/results.csv            the knowledge base, one row per field
    DIR/fields/NAME.xml        every field it did not reach
    DIR/baseline/results.csv   the VFH comparison planner on the same fields
    DIR/baseline/fields/       ... and the fields it did not reach
    DIR/sweep.json             what was run, how, how long (not compared)
"""
from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from .files import write_atomic
from .sim import COLUMNS

SUBDIR = {"kb": "", "vfh": "baseline"}


def csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow([r[c] for c in COLUMNS])
    return buf.getvalue()


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if rows and list(rows[0]) != list(COLUMNS):
        raise ValueError(f"{path}: error: not a results.csv (columns {', '.join(rows[0])})")
    return rows


def ordered(rows: dict, planner: str, family_order: list[str]) -> list[dict]:
    rank = {f: i for i, f in enumerate(family_order)}
    mine = [r for (p, _, _), r in rows.items() if p == planner]
    return sorted(mine, key=lambda r: (rank.get(r["family"], len(rank)), r["family"], int(r["index"])))


def write_sweep(out_dir: Path, rows: dict, planners, family_order: list[str], meta: dict) -> dict[str, Path]:
    """Write every planner's results.csv and failing fields; returns the CSV paths."""
    paths = {}
    for p in planners:
        folder = out_dir / SUBDIR[p]
        mine = ordered(rows, p, family_order)
        for old in sorted((folder / "fields").glob("*.xml")):   # a previous sweep's
            old.unlink()
        for r in mine:
            if r.get("scenario"):
                write_atomic(folder / "fields" / f"{r['family']}-{r['seed']}-{r['index']}.xml", r["scenario"])
        write_atomic(folder / "results.csv", csv_text(mine))
        paths[p] = folder / "results.csv"
    write_atomic(out_dir / "sweep.json", json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return paths
