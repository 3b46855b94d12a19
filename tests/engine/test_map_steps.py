"""The object maps' table steps (generator/robutt_gen/mapsteps.py, read by
rb_fuzzify.c: axis_terms) change speed, never results: the one runtime
built with the generated steps and built with tables generated without
them (MAP_STEPS 0: every object takes the region search) gives the same
outputs, statuses, activations and rule strengths, bit for bit, on every
test base and on environments from 0 to 50 obstacles, with hysteresis
state carried from step to step; and at every raw clearance and heading
of one obstacle. (Before issue 20 this compared the host's speed copies
with the generic walk; there is one path now, and what it precomputes is
what this compares.)"""
from __future__ import annotations

import random
import shutil
from pathlib import Path

import pytest

import enginelib as L
import variants as V
from robutt_gen import mapsteps

N_ENVS = 20000
BASES = {
    **V.BASES,
    "marmot-clip": None,  # the paper's MARMOT with the second desirability form
    "marmot-distance": None,  # the paper's, by centre distance, not clearance: the 2x2 map without its constants
}


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, f"{path.name}: {old!r}"
    path.write_text(text.replace(old, new, 1))


def _base(name: str, tmp: Path) -> Path:
    if BASES[name] is not None:
        return BASES[name]
    kb_dir = tmp / name
    shutil.copytree(BASES["marmot_paper"], kb_dir)
    if name == "marmot-clip":
        _edit(kb_dir / "rules.xml", '<blending desirability="scale"', '<blending desirability="clip"')
    else:
        _edit(kb_dir / "kb.xml", 'source="clearance"', 'source="distance"')
    return kb_dir


def _build(kb_dir: Path, out: Path, steps: bool, monkeypatch) -> tuple[Path, int]:
    with monkeypatch.context() as m:
        if not steps:
            m.setattr(mapsteps, "MAP_STEPS", 0)
        exe = L.build_driver(kb_dir, out, trace=True)
    n = int(next(ln for ln in (out / "gen" / "robutt_kb.c").read_text().splitlines()
                 if ln.strip().startswith(".n_steps")).split("=")[1].strip(" u,"))
    return exe, n


@pytest.mark.parametrize("name", sorted(BASES))
def test_map_steps_change_no_output(name, tmp_path, monkeypatch):
    kb_dir = _base(name, tmp_path)
    kb = L.load(kb_dir)
    if name == "marmot-clip":
        assert kb.desirability == "clip"
    rng = random.Random(20261212)
    lines = [L.env_line(L.random_env(rng, kb, rng.randint(0, 50), target=(i % 10 != 9)), kb) for i in range(N_ENVS)]
    fast_exe, n_fast = _build(kb_dir, tmp_path / "steps", True, monkeypatch)
    plain_exe, n_plain = _build(kb_dir, tmp_path / "plain", False, monkeypatch)
    assert n_plain == 0
    if name in ("marmot_paper", "marmot-clip", "marmot-distance"):
        # the paper's 2x2 obstacle map; the default MARMOT's cones are too
        # many for the table-step budget (mapsteps.MAP_STEPS), so it has none
        assert n_fast > 0, "the paper MARMOT's obstacle class should have table steps"
    fast = L.run_driver(fast_exe, lines, stateful=True)
    plain = L.run_driver(plain_exe, lines, stateful=True)
    assert len(fast) == len(plain) == N_ENVS
    fired = sum(1 for ln in plain if ln.split()[0] == "0")
    assert fired > N_ENVS // 2, "too few steps fired for the comparison to mean much"
    for i, (a, b) in enumerate(zip(fast, plain)):
        assert a == b, f"env {i}: with table steps {a!r}, without {b!r}"


@pytest.mark.parametrize("name", ["marmot_paper", "marmot-distance"])
def test_map_steps_at_every_clearance_and_heading(name, tmp_path, monkeypatch):
    """The table steps against the region search at every raw value: one
    obstacle at each sixteenth of a mm of clearance up to 1.1 m, then at
    each sixteenth of a degree over two turns either way at each distance
    knot and just past it, beside a fixed target."""
    kb_dir = _base(name, tmp_path)
    kb = L.load(kb_dir)
    cls = {c: i for i, c in enumerate(kb.classes)}
    target = f"{cls['target']} {2000 * 16} {30 * 16} {5 * 16}"
    ob = cls["obstacle"]
    headings = [0, 1, 45 * 16, 22 * 16 + 9, 300 * 16 + 15, -90 * 16 - 3]
    lines = [f"2 {target} {ob} {d} {headings[d % len(headings)]} 0" for d in range(0, 1100 * 16 + 1)]
    for mm in (0, 350, 600, 700, 800, 1000):
        for d in (mm * 16, mm * 16 + 1):
            lines += [f"2 {target} {ob} {d} {h} 0" for h in range(-720 * 16, 720 * 16 + 1)]
    fast_exe, n_fast = _build(kb_dir, tmp_path / "steps", True, monkeypatch)
    plain_exe, _ = _build(kb_dir, tmp_path / "plain", False, monkeypatch)
    assert n_fast > 0
    fast = L.run_driver(fast_exe, lines)
    plain = L.run_driver(plain_exe, lines)
    assert len(fast) == len(plain) == len(lines)
    for line, a, b in zip(lines, fast, plain):
        assert a == b, f"{line}: with table steps {a!r}, without {b!r}"
