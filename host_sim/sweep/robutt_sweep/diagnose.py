"""diagnose.py - why the knowledge base did not reach a field: every
time-out and collision of a sweep run again with `--trace`, and sorted into
kinds from the last seconds of its trace (docs/sweep.md, *Why not reached*).

A sweep says how often a base fails; a knowledge engineer needs to know
how, to know which rules to look at: a robot standing still because no rule
fired wants other rules than one swinging between two detours, or one still
driving when time ran out. The kinds (the first that applies):

    time-out   unsure      most steps of the window defaulted: no behaviour
                           fired, the outputs' defaults stopped the robot
               held        not moving, the safety envelope cutting most
                           steps: the rules drive into an obstacle
               stopped     no wheel command in most steps: its own rules
                           stop it
               dithering   moving, but ending within DITHER_MM of where the
                           window began
               on its way  still getting somewhere at the time-out
    collision  unsure      the step of the contact defaulted
               at rest     no wheel command at the contact: run into by an
                           obstacle that moves
               moving      driving at the contact

The window is the last WINDOW_S of the run. Each row also names the leading
behaviour of the window: the one of the highest desirability (weight x
trigger degree, the weights read from the base's rules) in most of its
steps, the behaviour whose rules to read first.
"""
from __future__ import annotations

import csv
import subprocess
import tempfile
from collections import Counter
from pathlib import Path

from .files import write_atomic

WINDOW_S = 3.0     # long enough to tell a swing between two ways from progress, at 1-2 swings a second
DITHER_MM = 300.0  # net displacement over the window below which the robot is going nowhere
MOVING_MM = 50.0   # net displacement below which a held robot has not moved (the envelope lets it creep)
COLUMNS = ("field", "outcome", "kind", "leading", "net_mm", "path_mm", "unsure_share", "limited_share")
KINDS = {"timeout": ("unsure", "held", "stopped", "dithering", "on its way"),
         "collision": ("unsure", "at rest", "moving")}
EXPLAIN = {
    ("timeout", "unsure"): "no behaviour fired: the outputs' defaults stopped the robot",
    ("timeout", "held"): "not moving: its rules drive into an obstacle and the safety envelope cuts that",
    ("timeout", "stopped"): "its own rules command no motion",
    ("timeout", "dithering"): f"moving, but within {DITHER_MM:g} mm of where the last {WINDOW_S:g} s began",
    ("timeout", "on its way"): "still getting somewhere when time ran out",
    ("collision", "unsure"): "no behaviour fired at the contact: standing on the outputs' defaults",
    ("collision", "at rest"): "no wheel command at the contact: run into by a moving obstacle",
    ("collision", "moving"): "driving at the contact",
}


def weights(kb_dir: Path | None) -> dict[str, float]:
    """behaviour name -> weight, as the generator reads the base (its model,
    robutt_gen.model: the rules files kb.xml names, weight 1 where not
    given); {} for a folder that is not a valid base"""
    from robutt_gen.diag import Diagnostics, KbError
    from robutt_gen.model import build
    if kb_dir is None or not (Path(kb_dir) / "kb.xml").is_file():
        return {}
    diags = Diagnostics()
    try:
        kb = build(Path(kb_dir), diags)
    except KbError:
        return {}
    if kb is None or any(d.severity == "error" for d in diags.items):
        return {}
    return {beh.name: beh.weight for beh in kb.behaviours}


def classify(trace: list[dict], outcome: str, behaviours: list[str], w: dict[str, float]) -> dict:
    """kind, leading behaviour and the window's figures of one trace (rows of
    trace.csv as dicts, the start row first)"""
    steps = trace[1:] or trace
    t_end = float(steps[-1]["t"])
    # from the step at the window's start: its displacement spans WINDOW_S exactly
    win = [r for r in steps if float(r["t"]) >= t_end - WINDOW_S - 1e-9] or steps[-1:]
    x0, y0 = float(win[0]["x"]), float(win[0]["y"])
    net = ((float(win[-1]["x"]) - x0) ** 2 + (float(win[-1]["y"]) - y0) ** 2) ** 0.5
    path = sum(((float(b["x"]) - float(a["x"])) ** 2 + (float(b["y"]) - float(a["y"])) ** 2) ** 0.5
               for a, b in zip(win, win[1:]))
    wheels = [k for k in win[0] if k.startswith("wheel")]

    def commands(r):
        return any(float(r[k]) != 0.0 for k in wheels)

    unsure = sum(r["status"] != "ok" for r in win) / len(win)
    limited = sum(float(r["envelope_cut"]) > 0.0 for r in win) / len(win)
    moving_cmd = sum(commands(r) for r in win) / len(win)
    lead = Counter()
    for r in win:
        d = [(w.get(b, 1.0) * float(r[b]), b) for b in behaviours if float(r[b]) > 0.0]
        if d:
            lead[max(d)[1]] += 1
    leading = min(lead, key=lambda b: (-lead[b], b)) if lead else "-"
    last = win[-1]
    if outcome == "collision":
        kind = "unsure" if last["status"] != "ok" else "moving" if commands(last) else "at rest"
    elif unsure >= 0.5:
        kind = "unsure"
    elif net < MOVING_MM and limited >= 0.5:
        kind = "held"   # the envelope's cut leaves the wheels at 0: the cut, not the wheels, shows the wish
    elif moving_cmd < 0.5:
        kind = "stopped"
    elif net < DITHER_MM:
        kind = "dithering"
    else:
        kind = "on its way"
    return {"kind": kind, "leading": leading, "net_mm": f"{net:.0f}", "path_mm": f"{path:.0f}",
            "unsure_share": f"{unsure:.2f}", "limited_share": f"{limited:.2f}"}


def diagnose(out_dir: Path, sim: Path, rows: list[dict], kb_dir: Path | None) -> list[dict]:
    """Every time-out and collision of rows (the base's results.csv) run again
    from fields/ with a trace; DIR/diagnosis.csv (sorted as results.csv)
    and its rows. A field that will not run again is left out."""
    w = weights(kb_dir)
    out = []
    for r in rows:
        if r["outcome"] not in KINDS:
            continue
        name = f"{r['family']}-{r['seed']}-{r['index']}"
        scen = Path(out_dir) / "fields" / f"{name}.xml"
        if not scen.exists():
            continue
        with tempfile.TemporaryDirectory() as tmp:
            trace = Path(tmp) / "trace.csv"
            subprocess.run([str(sim), "run", str(scen), "--trace", str(trace), "--quiet"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=60)
            if not trace.exists():
                continue
            with open(trace, newline="") as f:
                reader = csv.DictReader(f)
                head = reader.fieldnames or []
                tr = list(reader)
        if len(tr) < 2 or "envelope_cut" not in head or "canopen" not in head:
            continue
        behaviours = head[head.index("envelope_cut") + 1:head.index("canopen")]
        out.append({"field": name, "outcome": r["outcome"], **classify(tr, r["outcome"], behaviours, w)})
    text = ",".join(COLUMNS) + "\n" + "".join(",".join(d[c] for c in COLUMNS) + "\n" for d in out)
    write_atomic(Path(out_dir) / "diagnosis.csv", text)
    return out


def table(diag: list[dict], n_fields: int) -> list[list[str]]:
    """The report's rows: outcome, kind, count, share of all fields, what it
    means, the leading behaviours (most frequent first), up to 4 examples"""
    rows = []
    for outcome, kinds in KINDS.items():
        for kind in kinds:
            mine = [d for d in diag if d["outcome"] == outcome and d["kind"] == kind]
            if not mine:
                continue
            lead = Counter(d["leading"] for d in mine)
            leads = ", ".join(f"{b} {lead[b]}" for b in sorted(lead, key=lambda b: (-lead[b], b))[:3])
            rows.append([outcome, kind, str(len(mine)), f"{100.0 * len(mine) / n_fields:.1f} %",
                         EXPLAIN[(outcome, kind)], leads, " ".join(d["field"] for d in mine[:4])])
    return rows
