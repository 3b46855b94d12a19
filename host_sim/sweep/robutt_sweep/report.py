"""report.py - DIR/report.md and DIR/report.html of a sweep folder.

Per family and planner: reach, collision and time-out rates with 95 % Wilson
intervals, path efficiency (path length over the straight line, reached
fields), minimum clearance; a clearance histogram; the knowledge base's worst
fields (deepest collisions, then time-outs), re-run here with a trace and
drawn by host_sim/tools/plot_trajectory.py; why each field was not reached
(diagnose.py).
"""
from __future__ import annotations

import importlib.util
import json
import statistics
import subprocess
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .doc import markdown, to_html  # noqa: E402
from .files import write_atomic  # noqa: E402
from .results import read_csv  # noqa: E402
from .sim import REPO  # noqa: E402
from .stats import wilson  # noqa: E402

NAMES = {"kb": "knowledge base", "vfh": "VFH baseline"}
WORST = 6


def plot_tool():
    spec = importlib.util.spec_from_file_location("plot_trajectory", REPO / "host_sim/tools/plot_trajectory.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def rate(k: int, n: int) -> str:
    lo, hi = wilson(k, n)
    return f"{100.0 * k / n:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]" if n else "-"


def hit_moves(folder: Path, r: dict) -> bool | None:
    """Did the obstacle of a collision move? From the saved field (None if
    it is not there)."""
    from lxml import etree
    f = folder / "fields" / f"{r['family']}-{r['seed']}-{r['index']}.xml"
    if not f.exists():
        return None
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
    for el in etree.parse(str(f), parser).getroot():
        if el.get("name") == r["hit"]:
            return el.get("vx") is not None or el.find("waypoint") is not None
    return None


def summary(rows: list[dict], folder: Path | None = None) -> dict:
    n = len(rows)
    c = {o: sum(r["outcome"] == o for r in rows) for o in ("reached", "collision", "timeout", "error")}
    eff = [float(r["path_length_mm"]) / float(r["straight_mm"]) for r in rows
           if r["outcome"] == "reached" and r["straight_mm"] and float(r["straight_mm"]) > 0]
    clr = [float(r["min_clearance_mm"]) for r in rows if r["min_clearance_mm"] not in ("", None)]
    static = None
    if folder is not None:
        static = sum(hit_moves(folder, r) is False for r in rows if r["outcome"] == "collision")
    return {"n": n, **c, "static": static, "eff": statistics.median(eff) if eff else None,
            "clear": statistics.median(clr) if clr else None,
            "limited": sum(int(r["limited_steps"] or 0) for r in rows)}


def table_rows(by_planner: dict[str, list[dict]], families: list[str], folders: dict[str, Path]) -> list[list[str]]:
    out = []
    for fam in families + ["all"]:
        for p, rows in by_planner.items():
            mine = rows if fam == "all" else [r for r in rows if r["family"] == fam]
            if not mine:
                continue
            s = summary(mine, folders[p])
            out.append([f"{fam}: {NAMES[p]}", str(s["n"]), rate(s["reached"], s["n"]), rate(s["collision"], s["n"]),
                        str(s["static"]), rate(s["timeout"], s["n"]), str(s["error"]),
                        "-" if s["eff"] is None else f"{s['eff']:.3f}",
                        "-" if s["clear"] is None else f"{s['clear']:.0f}"])
    return out


def clearance_histogram(by_planner: dict[str, list[dict]], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 3.5))
    bins = [-50 + 25 * i for i in range(43)]   # -50 .. 1000 mm
    for p, rows in by_planner.items():
        v = [min(1000.0, max(-50.0, float(r["min_clearance_mm"]))) for r in rows if r["min_clearance_mm"]]
        ax.hist(v, bins=bins, histtype="step", lw=1.5, label=NAMES[p])
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("minimum clearance over the run [mm] (robot rim to obstacle edge; < 0: contact)")
    ax.set_ylabel("fields")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def worst_fields(rows: list[dict]) -> list[dict]:
    bad = [r for r in rows if r["outcome"] in ("collision", "timeout")]
    return sorted(bad, key=lambda r: (r["outcome"] != "collision", float(r["min_clearance_mm"] or 1e9),
                                      r["family"], int(r["index"])))[:WORST]


def draw_worst(out_dir: Path, sim: Path | None, rows: list[dict]) -> list[tuple[dict, str, str | None]]:
    """Each worst field run again: its trajectory plot, and its workbench page
    (docs/workbench.md) to step through why the robot did what it did."""
    if sim is None or not Path(sim).exists():
        return []
    for old in sorted((out_dir / "worst").glob("*.*")):   # a previous report's
        old.unlink()
    tool, drawn = plot_tool(), []
    for r in rows:
        name = f"{r['family']}-{r['seed']}-{r['index']}"
        scen = out_dir / "fields" / f"{name}.xml"
        if not scen.exists():
            continue
        with tempfile.TemporaryDirectory() as tmp:
            trace, res = Path(tmp) / "trace.csv", Path(tmp) / "result.json"
            page = out_dir / "worst" / f"{name}.html"
            page.parent.mkdir(parents=True, exist_ok=True)
            subprocess.run([str(sim), "run", str(scen), "--trace", str(trace), "--result", str(res), "--quiet",
                            "--html", str(page)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=60)
            if not trace.exists():
                continue
            result = json.loads(res.read_text()) if res.exists() else None
            tool.plot(tool.load_scenario(scen), tool.load_trace(trace), result, out_dir / "worst" / name)
        drawn.append((r, f"worst/{name}.png", f"worst/{name}.html" if page.exists() else None))
    return drawn


def write_report(out_dir: Path, sim: Path | None = None) -> Path:
    out_dir = Path(out_dir)
    meta = json.loads((out_dir / "sweep.json").read_text())
    by_planner = {"kb": read_csv(out_dir / "results.csv")}
    folders = {"kb": out_dir, "vfh": out_dir / "baseline"}
    if (out_dir / "baseline" / "results.csv").exists():
        by_planner["vfh"] = read_csv(out_dir / "baseline" / "results.csv")
    families = meta["family_order"]
    b = [("h", 1, f"Sweep of {meta['kb']}"),
         ("p", f"Seed {meta['seed']}; families {', '.join(f'{f} x {n}' for f, n in meta['counts'])}; "
               f"{meta['workers']} workers ({meta['backend']}); {meta['elapsed_s']:.1f} s, "
               f"{meta['fields_per_s']:.1f} fields per second. robutt-sim sha256 {meta['sim_sha256'][:16]}.")]
    if meta.get("interrupted"):
        b.append(("p", f"INTERRUPTED (Ctrl-C): {meta['rows_done']} of {meta['rows_planned']} fields done; "
                       "the rates below are over the fields done only."))
    b += [("h", 2, "Outcomes"),
          ("p", "Rates with 95 % Wilson intervals. Static: collisions with an obstacle that does not move. "
                "Efficiency: median path length over the straight line (start to the target's reach circle), "
                "reached fields. Clearance: median of each field's minimum robot-rim to obstacle-edge gap [mm]. "
                "The VFH baseline (docs/sweep.md) is the row to beat."),
          ("table", ["family: planner", "fields", "reached", "collided", "static", "timed out", "errors",
                     "efficiency", "clearance"], table_rows(by_planner, families, folders))]
    clearance_histogram(by_planner, out_dir / "clearance.png")
    b += [("h", 2, "Minimum clearance"), ("img", "clearance.png", "minimum clearance per field, both planners")]
    if sim is not None and Path(sim).exists():
        from .diagnose import WINDOW_S, diagnose, table
        diag = diagnose(out_dir, sim, by_planner["kb"], Path(meta["kb"]))
        b += [("h", 2, "Why not reached"),
              ("p", f"Every time-out and collision of the knowledge base, run again with a trace and sorted by "
                    f"what the last {WINDOW_S:g} s of it show (docs/sweep.md); leading: the behaviour of the "
                    "highest desirability in most of those steps, whose rules to read first. One row per field "
                    "in diagnosis.csv."),
              ("table", ["outcome", "kind", "fields", "of all", "what the trace shows", "leading", "for example"],
               table(diag, len(by_planner["kb"])))]
    worst = worst_fields(by_planner["kb"])
    b += [("h", 2, "Worst fields of the knowledge base"),
          ("p", "Collisions with the deepest contact first, then time-outs. Each is saved in fields/: "
                "`robutt-sim run fields/NAME.xml` reproduces it."),
          ("table", ["field", "outcome", "hit", "min clearance", "loops"],
           [[f"{r['family']}-{r['seed']}-{r['index']}", r["outcome"], r["hit"], r["min_clearance_mm"], r["loops"]]
            for r in worst])]
    for r, img, page in draw_worst(out_dir, sim, worst):
        b.append(("img", img, f"{r['family']} {r['index']}: {r['outcome']}"))
        if page is not None:
            b.append(("link", page, f"step through {r['family']} {r['index']} in the workbench"))
    errors = [r for rows in by_planner.values() for r in rows if r["outcome"] == "error"]
    if errors:
        b += [("h", 2, "Errors"), ("table", ["field", "message"],
                                   [[f"{r['family']}-{r['seed']}-{r['index']}", r["hit"]] for r in errors[:50]])]
    write_atomic(out_dir / "report.md", markdown(b))
    write_atomic(out_dir / "report.html", to_html(f"Sweep of {meta['kb']}", b))
    return out_dir / "report.md"


def figure_line(out_dir: Path) -> str:
    meta = json.loads((Path(out_dir) / "sweep.json").read_text())
    parts = [f"sweep: {meta['rows_done']} fields in {meta['elapsed_s']:.1f} s ({meta['fields_per_s']:.1f}/s, "
             f"{meta['workers']} workers)"]
    for p, rel in (("kb", "results.csv"), ("vfh", "baseline/results.csv")):
        f = Path(out_dir) / rel
        if f.exists():
            s = summary(read_csv(f))
            n = s["n"] or 1
            parts.append(f"{NAMES[p]} reached {100 * s['reached'] / n:.1f} %, collided {100 * s['collision'] / n:.1f} %,"
                         f" timed out {100 * s['timeout'] / n:.1f} %")
    return "; ".join(parts)
