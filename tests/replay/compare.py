#!/usr/bin/env python3
"""compare.py EXPECTED ACTUAL - compare two candump -L logs frame for frame.

Frames must agree in order, identifier, DLC and data, and in time within
--tol-ms (default: one control period, --period-ms). Time stamps are taken
relative to each log's first frame unless --absolute. On the first
difference it prints both frames decoded in words (NMT, SDO, PDO, SYNC,
EMCY, heartbeat) with a few frames of context, and exits 1. Exit 0 when
the logs match, 2 on unreadable input (`file:line: error: ...`).

--only master|drives:NODES keeps one side of a bus log before comparing.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import canlog  # noqa: E402


def select(frames, only):
    if not only:
        return frames
    if only.startswith("drives:"):
        nodes = {int(x) for x in only[7:].split(",")}
        return [f for f in frames if canlog.is_drive_frame(f, nodes)]
    if only.startswith("master:"):
        nodes = {int(x) for x in only[7:].split(",")}
        return [f for f in frames if not canlog.is_drive_frame(f, nodes)]
    raise ValueError(f"--only {only!r}: want master:NODES or drives:NODES")


def first_difference(exp, act, tol_s, absolute=False):
    """None when the logs match, else (index, reason)."""
    e0 = 0.0 if absolute or not exp else exp[0].t
    a0 = 0.0 if absolute or not act else act[0].t
    for i in range(min(len(exp), len(act))):
        e, a = exp[i], act[i]
        why = []
        if (e.id, e.ext, e.rtr) != (a.id, a.ext, a.rtr):
            why.append("identifier")
        if e.dlc != a.dlc:
            why.append(f"DLC ({e.dlc} expected, {a.dlc} actual)")
        elif e.data != a.data:
            why.append("data")
        dt = (a.t - a0) - (e.t - e0)
        if abs(dt) > tol_s:
            why.append(f"time ({dt * 1e3:+.1f} ms, tolerance {tol_s * 1e3:.1f} ms)")
        if why:
            return i, "differs in " + ", ".join(why)
    if len(exp) != len(act):
        i = min(len(exp), len(act))
        which = "actual log ends early" if len(act) < len(exp) else "actual log has extra frames"
        return i, f"{which} ({len(exp)} expected, {len(act)} actual)"
    return None


def show(fr, t0):
    if fr is None:
        return "(none)"
    return f"+{fr.t - t0:9.4f} s  {canlog.format_line(fr).split(' ', 2)[2]:<22} {canlog.describe(fr)}"


def report(exp, act, diff, exp_name, act_name, context=3):
    i, why = diff
    e0 = exp[0].t if exp else 0.0
    a0 = act[0].t if act else 0.0
    lines = [f"{exp_name}: frame {i + 1} {why}"]
    lines.append("  context (expected, matching):")
    for k in range(max(0, i - context), i):
        lines.append("    " + show(exp[k], e0))
    lines.append("  expected: " + show(exp[i] if i < len(exp) else None, e0))
    lines.append("  actual:   " + show(act[i] if i < len(act) else None, a0)
                 + f"   [{act_name}, frame {i + 1}]")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description="compare two candump -L logs frame by frame")
    p.add_argument("expected")
    p.add_argument("actual")
    p.add_argument("--period-ms", type=float, default=20.0)
    p.add_argument("--tol-ms", type=float, help="time tolerance (default: one period)")
    p.add_argument("--absolute", action="store_true", help="compare raw time stamps")
    p.add_argument("--only", help="master:NODES or drives:NODES")
    a = p.parse_args(argv)
    try:
        exp = select(canlog.read_log(a.expected), a.only)
        act = select(canlog.read_log(a.actual), a.only)
    except (canlog.LogError, ValueError) as e:
        print(e, file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{e.filename}:0: error: {e.strerror}", file=sys.stderr)
        return 2
    tol = (a.tol_ms if a.tol_ms is not None else a.period_ms) * 1e-3
    diff = first_difference(exp, act, tol, a.absolute)
    if diff is None:
        print(f"compare: {len(exp)} frames match ({a.actual} against {a.expected})")
        return 0
    print(report(exp, act, diff, a.expected, a.actual))
    return 1


if __name__ == "__main__":
    sys.exit(main())
