"""Helpers for the knowledge-compiler tests: paths, running robutt-gen the
way a user does (a subprocess, for exit codes and stderr), in-process
evaluation, variants of the small base, and the synthetic large base."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from lxml import etree

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SMALL = HERE / "bases" / "small"
PAPER = HERE / "bases" / "paper"
BROKEN = HERE / "broken"
WARNINGS = HERE / "warnings"
MARMOT = ROOT / "knowledge" / "marmot_paper"  # the paper's MARMOT: the tests' hand-computed values are its
PY = sys.executable  # the .venv's python: robutt_gen is installed there


def robutt_gen(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    """`python -m robutt_gen ARGS` as a user runs it."""
    return subprocess.run([PY, "-m", "robutt_gen", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


def variant(tmp: Path, name: str, base: Path = SMALL, subs=(), files=None) -> Path:
    """A copy of `base` in tmp/name. `subs` are (file, old, new) text edits,
    each of which must match exactly once (so a stale edit fails loudly);
    `files` maps file names to whole new contents."""
    d = tmp / name
    shutil.copytree(base, d)
    for fname, old, new in subs:
        p = d / fname
        text = p.read_text()
        assert text.count(old) == 1, f"{fname}: '{old}' occurs {text.count(old)} times"
        p.write_text(text.replace(old, new))
    for fname, text in (files or {}).items():
        (d / fname).write_text(text)
    return d


def env_xml(objs) -> str:
    """Objects [(cls, distance, heading, radius)] in the paper's Table I form."""
    lines = ["<?xml version=\"1.0\"?>", "<object>"]
    for i, (cls, dist, head, rad) in enumerate(objs):
        lines.append(f"  <{cls}><name>O{i}</name><distance>{dist}</distance>"
                     f"<heading>{head}</heading><radius>{rad}</radius></{cls}>")
    lines.append("</object>")
    return "\n".join(lines) + "\n"


class Out:
    """`robutt-gen eval` output, parsed."""

    def __init__(self, text: str):
        self.text = text
        root = etree.fromstring(text.encode())
        self.status = root.findtext("status")
        self.defaults = sorted(e.get("output") for e in root.findall("default"))
        self.rules_evaluated = int(root.findtext("rules_evaluated"))
        self.activation = {e.get("name"): float(e.get("activation")) for e in root.findall("behaviour")}
        self.active = {e.get("name"): e.get("active") == "true" for e in root.findall("behaviour")}
        skip = {"status", "default", "behaviour", "rules_evaluated", "cells", "fired"}
        self.value = {e.tag: float(e.text) for e in root if e.tag not in skip}


def evaluate(kb_dir: Path, objs, tmp: Path) -> Out:
    """Run `robutt-gen eval KB ENV` in-process (same code path as the
    command, without a process start per environment)."""
    import contextlib
    import io

    from robutt_gen import cli
    env = tmp / f"env{len(list(tmp.glob('env*.xml')))}.xml"
    env.write_text(env_xml(objs))
    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        rc = cli.main(["eval", str(kb_dir), str(env)])
    assert rc == 0, err.getvalue()
    return Out(buf.getvalue())


def synthetic_rules(n_rules: int) -> str:
    """A rules.xml for the sets of bases/small with n_rules rules spread
    over four behaviours, each a nested antecedent over both classes."""
    dist = ["close", "far"]
    head = ["N", "NE", "E", "S", "W", "NW"]
    speed, jog = ["stop", "slow", "fast"], ["left", "zero", "right"]
    out = ["<?xml version=\"1.0\"?>", "<rules>"]
    per = -(-n_rules // 4)
    k = 0
    for b in range(4):
        out.append(f"  <behaviour name=\"b{b}\" weight=\"{0.4 + 0.2 * (b % 3):.1f}\">")
        out.append(f"    <trigger threshold=\"0.05\"><obstacle>{dist[b % 2]}</obstacle></trigger>")
        for _ in range(per):
            if k == n_rules:
                break
            d1, h1 = dist[k % 2], head[(k // 2) % 6]
            d2, h2 = dist[(k // 12) % 2], head[(k // 24) % 6]
            out.append(f"    <rule><speed>{speed[k % 3]}</speed><phy>{head[(k * 5) % 6]}</phy>"
                       f"<jog>{jog[(k // 3) % 3]}</jog>"
                       f"<and><target>{d1}</target><target>{h1}</target>"
                       f"<or><not><and><obstacle>{d2}</obstacle><obstacle>{h2}</obstacle></and></not>"
                       f"<obstacle>{head[(k + 3) % 6]}</obstacle></or></and></rule>")
            k += 1
        out.append("  </behaviour>")
    out.append("</rules>")
    return "\n".join(out) + "\n"


def synthetic_base(tmp: Path, n_rules: int) -> Path:
    """bases/small with a generated rules.xml of n_rules rules."""
    d = tmp / f"synthetic_{n_rules}"
    shutil.copytree(SMALL, d)
    (d / "rules.xml").write_text(synthetic_rules(n_rules))
    return d
