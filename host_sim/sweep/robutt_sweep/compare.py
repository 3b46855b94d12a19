"""compare.py - two sweeps of the same fields, paired: `robutt-sweep compare A B`.

Fields are paired by (family, seed, index); both folders must hold the same
fields. Per family and over all: reached in A, in B, in both, in A only, in
B only, and the exact McNemar p-value of the discordant pairs. A table
(stdout, compare.md) and a plot of the reach rates with Wilson intervals.
Where the sweeps' reports sorted their failures (diagnosis.csv,
diagnose.py), what became of each kind of A's failures in B, and of what
kind B's new failures are: what a change fixed, and what it broke.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .diagnose import KINDS  # noqa: E402
from .doc import markdown  # noqa: E402
from .files import write_atomic  # noqa: E402
from .params import FamilyError  # noqa: E402
from .results import read_csv  # noqa: E402
from .stats import mcnemar_exact, wilson  # noqa: E402


def _load(folder: Path) -> dict[tuple[str, str, int], dict]:
    f = Path(folder) / "results.csv"
    if not f.is_file():
        raise FamilyError(f"{f}: error: no results.csv (not a sweep folder)")
    try:
        rows = read_csv(f)
    except ValueError as e:
        raise FamilyError(str(e)) from None
    return {(r["family"], r["seed"], int(r["index"])): r for r in rows}


def paired(a: dict, b: dict) -> list[tuple[dict, dict]]:
    if set(a) != set(b):
        raise FamilyError(f"the sweeps hold different fields ({len(set(a) - set(b))} only in the first, "
                          f"{len(set(b) - set(a))} only in the second): run both with the same families, "
                          f"counts and seed")
    return [(a[k], b[k]) for k in sorted(a)]


def compare_rows(pairs: list[tuple[dict, dict]]) -> list[list[str]]:
    fams = sorted({ra["family"] for ra, _ in pairs})
    out = []
    for fam in fams + ["all"]:
        mine = [(x, y) for x, y in pairs if fam == "all" or x["family"] == fam]
        ra = [x["outcome"] == "reached" for x, _ in mine]
        rb = [y["outcome"] == "reached" for _, y in mine]
        only_a = sum(x and not y for x, y in zip(ra, rb))
        only_b = sum(y and not x for x, y in zip(ra, rb))
        n = len(mine)
        out.append([fam, str(n), f"{100 * sum(ra) / n:.1f} %", f"{100 * sum(rb) / n:.1f} %",
                    str(sum(x and y for x, y in zip(ra, rb))), str(only_a), str(only_b),
                    f"{mcnemar_exact(only_a, only_b):.3g}"])
    return out


def plot(rows: list[list[str]], pairs, name_a: str, name_b: str, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    fams = [r[0] for r in rows]
    for k, (side, name) in enumerate(((0, name_a), (1, name_b))):
        xs, ys, err = [], [], [[], []]
        for i, fam in enumerate(fams):
            mine = [p[side] for p in pairs if fam == "all" or p[0]["family"] == fam]
            hit = sum(r["outcome"] == "reached" for r in mine)
            lo, hi = wilson(hit, len(mine))
            p = hit / len(mine)
            xs.append(i + (k - 0.5) * 0.3)
            ys.append(100 * p)
            err[0].append(100 * (p - lo))
            err[1].append(100 * (hi - p))
        ax.bar(xs, ys, width=0.3, yerr=err, capsize=3, label=name)
    ax.set_xticks(range(len(fams)), fams)
    ax.set_ylabel("reached [%] (95 % Wilson)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _diagnosis(folder: Path) -> dict[str, dict] | None:
    """field name -> diagnosis.csv row, or None if the folder has none (a
    report run without the simulator, or a baseline)"""
    import csv
    f = Path(folder) / "diagnosis.csv"
    if not f.is_file():
        return None
    with open(f, newline="") as fh:
        return {r["field"]: r for r in csv.DictReader(fh)}


def _kind(diag: dict | None, name: str) -> str:
    d = (diag or {}).get(name)
    return d["kind"] if d else "?"


def fate_rows(pairs: list[tuple[dict, dict]], diag_a: dict | None, diag_b: dict | None) -> list[list[str]]:
    """One row per kind of failure: A's failures of that kind and what they
    are in B (reached, the same outcome and kind, otherwise), then B's
    failures on fields A reached. Kinds from each side's diagnosis.csv
    ("?" where a side has none)."""
    order = [(o, k) for o, ks in KINDS.items() for k in ks] + [(o, "?") for o in KINDS]
    fate: dict[tuple[str, str], list[int]] = {}
    new: dict[tuple[str, str], int] = {}
    for ra, rb in pairs:
        name = f"{ra['family']}-{ra['seed']}-{ra['index']}"
        if ra["outcome"] in KINDS:
            key = (ra["outcome"], _kind(diag_a, name))
            f = fate.setdefault(key, [0, 0, 0, 0])
            f[0] += 1
            if rb["outcome"] == "reached":
                f[1] += 1
            elif rb["outcome"] == ra["outcome"] and _kind(diag_b, name) == key[1]:
                f[2] += 1
            else:
                f[3] += 1
        elif ra["outcome"] == "reached" and rb["outcome"] in KINDS:
            key = (rb["outcome"], _kind(diag_b, name))
            new[key] = new.get(key, 0) + 1
    out = [[f"A {o}: {k}", str(fate[(o, k)][0]), *map(str, fate[(o, k)][1:])] for o, k in order if (o, k) in fate]
    out += [[f"new in B {o}: {k}", str(new[(o, k)]), "", "", ""] for o, k in order if (o, k) in new]
    return out


def compare(dir_a: Path, dir_b: Path, out: Path) -> str:
    pairs = paired(_load(dir_a), _load(dir_b))
    if not pairs:
        raise FamilyError(f"{dir_a}/results.csv: error: no fields")
    rows = compare_rows(pairs)
    name_a, name_b = str(dir_a), str(dir_b)
    blocks = [("h", 1, f"Paired comparison: {name_a} (A) and {name_b} (B)"),
              ("p", "Same fields paired by family, seed and index. p: exact two-sided McNemar test on the fields "
                    "reached by one only."),
              ("table", ["family", "fields", "A reached", "B reached", "both", "A only", "B only", "McNemar p"],
               rows),
              ("img", "compare.png", "reach rates, 95 % Wilson intervals")]
    diag_a, diag_b = _diagnosis(dir_a), _diagnosis(dir_b)
    if diag_a is not None or diag_b is not None:
        blocks += [("h", 2, "What became of the failures"),
                   ("p", "Each kind of failure (docs/sweep.md, *Why not reached*; ? where that sweep has no "
                         "diagnosis.csv): A's fields of that kind and what they are in B, then B's failures on "
                         "fields A reached."),
                   ("table", ["failure", "fields", "reached in B", "the same in B", "other in B"],
                    fate_rows(pairs, diag_a, diag_b))]
    plot(rows, pairs, name_a, name_b, Path(out) / "compare.png")
    text = markdown(blocks)
    write_atomic(Path(out) / "compare.md", text)
    return text
