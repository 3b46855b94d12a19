#!/usr/bin/env python3
"""plot_trajectory.py - draw a robutt-sim run: robot path, heading arrows,
obstacles (with their tracks when they move), the target.

    plot_trajectory.py SCENARIO.xml TRACE.csv -o out/demo/trajectory [--result R.json]

writes out/demo/trajectory.png and out/demo/trajectory.svg. World frame as in
the scenario: x east, y north [mm]; heading clockwise from north.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from lxml import etree  # noqa: E402

RESERVED = {"robot", "goal", "time_slice", "timeout_loops", "reach_distance", "description"}
# without a <goal>, the goal is the object of this class (docs/scenario-format.md, "Compatibility")
LEGACY_GOAL_CLASS = "target"


def load_scenario(path: Path) -> dict:
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
    root = etree.parse(str(path), parser).getroot()
    robot = root.find("robot")
    sc = {
        "name": root.get("name", path.stem),
        "robot": {k: float(robot.get(k, "0")) for k in ("x", "y", "heading", "radius")},
        "objects": [],
        "reach": float((root.findtext("reach_distance") or "50").strip()),
    }
    for el in root:
        if not isinstance(el.tag, str) or el.tag in RESERVED:
            continue
        wps = [(float(w.get("t")), float(w.get("x")), float(w.get("y"))) for w in el.findall("waypoint")]
        sc["objects"].append({
            "cls": el.tag,
            "name": el.get("name", ""),
            "x": float(el.get("x")), "y": float(el.get("y")), "r": float(el.get("radius")),
            "vx": float(el.get("vx", "0")), "vy": float(el.get("vy", "0")),
            "wp": wps,
        })
    # the goal object's index in objects (None: survive) and the task
    goal = root.find("goal")
    sc["task"] = "reach" if goal is None else goal.get("task", "reach")
    sc["band"] = (float(goal.get("min")), float(goal.get("max"))) if sc["task"] == "follow" else None
    if goal is None:
        want = [i for i, o in enumerate(sc["objects"]) if o["cls"] == LEGACY_GOAL_CLASS]
    else:
        want = [i for i, o in enumerate(sc["objects"]) if goal.get("object") and o["name"] == goal.get("object")]
    sc["goal"] = want[0] if want else None
    return sc


def position(o: dict, t: float) -> tuple[float, float]:
    """Same motion model as host_sim/hs_scenario.c: constant velocity, or
    linear between waypoints and held after the last."""
    if not o["wp"]:
        return o["x"] + o["vx"] * t, o["y"] + o["vy"] * t
    t0, x0, y0 = 0.0, o["x"], o["y"]
    for (tw, xw, yw) in o["wp"]:
        if t <= tw:
            a = max(0.0, (t - t0) / (tw - t0))
            return x0 + a * (xw - x0), y0 + a * (yw - y0)
        t0, x0, y0 = tw, xw, yw
    return x0, y0


def load_trace(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for need in ("t", "x", "y", "heading"):
        if rows and need not in rows[0]:
            raise SystemExit(f"{path}:1: error: trace has no column '{need}'")
    return [{k: (float(v) if k in ("t", "x", "y", "heading") else v) for k, v in r.items()} for r in rows]


def moves(o: dict) -> bool:
    return bool(o["wp"]) or o["vx"] != 0.0 or o["vy"] != 0.0


def plot(sc: dict, rows: list[dict], result: dict | None, out: Path) -> list[Path]:
    fig, ax = plt.subplots(figsize=(7, 7))
    t_end = rows[-1]["t"] if rows else 0.0
    rr = sc["robot"]["radius"]
    xs = [r["x"] for r in rows]
    ys = [r["y"] for r in rows]
    for i, o in enumerate(sc["objects"]):
        target = i == sc["goal"]
        colour = "tab:green" if target else "tab:red"
        if moves(o):
            n = 50
            track = [position(o, t_end * i / n) for i in range(n + 1)]
            ax.plot([p[0] for p in track], [p[1] for p in track], ls=":", color=colour, lw=1)
            x0, y0 = position(o, 0.0)
            ax.add_patch(Circle((x0, y0), max(o["r"], 5), fill=False, ec=colour, ls="--", lw=0.8))
        x1, y1 = position(o, t_end)
        if target:
            # reach: the reach circle; follow: the band's two circles (goal gaps, at the end)
            for g in sc["band"] or (sc["reach"],):
                ax.add_patch(Circle((x1, y1), o["r"] + g, fill=False, ec=colour, ls="--", lw=1))
            ax.plot([x1], [y1], marker="*", ms=14, color=colour, label=f"{sc['task']} {o['name']}")
        else:
            ax.add_patch(Circle((x1, y1), max(o["r"], 5), color=colour, alpha=0.6))
    ax.plot(xs, ys, color="tab:blue", lw=1.5, label="robot centre")
    if rows:
        for r in (rows[0], rows[-1]):
            ax.add_patch(Circle((r["x"], r["y"]), rr, fill=False, ec="tab:blue", lw=0.8, alpha=0.7))
        step = max(1, len(rows) // 20)
        span = max(max(xs) - min(xs), max(ys) - min(ys), 2 * rr)
        arrow = 0.06 * span
        for r in rows[::step] + [rows[-1]]:
            h = math.radians(r["heading"])
            ax.annotate("", xy=(r["x"] + arrow * math.sin(h), r["y"] + arrow * math.cos(h)),
                        xytext=(r["x"], r["y"]),
                        arrowprops=dict(arrowstyle="->", color="tab:blue", lw=0.8))
    title = sc["name"]
    if result:
        title += (f": {result.get('outcome')} in {result.get('loops')} loops, "
                  f"{result.get('sim_time_s', 0):.2f} s, path {result.get('path_length_mm', 0):.0f} mm")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x east [mm]")
    ax.set_ylabel("y north [mm]")
    ax.set_aspect("equal")
    ax.autoscale_view()
    allx = xs + [position(o, t)[0] for o in sc["objects"] for t in (0.0, t_end)]
    ally = ys + [position(o, t)[1] for o in sc["objects"] for t in (0.0, t_end)]
    if allx:
        pad = rr + 100
        ax.set_xlim(min(allx) - pad, max(allx) + pad)
        ax.set_ylim(min(ally) - pad, max(ally) + pad)
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    out.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for ext in ("png", "svg"):
        p = out.with_suffix("." + ext)
        # no timestamps in the SVG: the same run gives the same file
        fig.savefig(p, dpi=120, metadata={"Date": None} if ext == "svg" else None)
        written.append(p)
    plt.close(fig)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", type=Path)
    ap.add_argument("trace", type=Path)
    ap.add_argument("-o", "--output", type=Path, required=True, help="output path without extension")
    ap.add_argument("--result", type=Path, help="result JSON of the run (for the title)")
    a = ap.parse_args(argv)
    try:
        sc = load_scenario(a.scenario)
    except (OSError, etree.XMLSyntaxError) as e:
        print(f"{a.scenario}: error: {e}", file=sys.stderr)
        return 2
    try:
        rows = load_trace(a.trace)
    except OSError as e:
        print(f"{a.trace}: error: {e}", file=sys.stderr)
        return 2
    result = None
    res_path = a.result or a.trace.with_name("result.json")
    if res_path.exists():
        result = json.loads(res_path.read_text())
    for p in plot(sc, rows, result, a.output):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
