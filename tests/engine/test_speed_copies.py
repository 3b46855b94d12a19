"""RB_CFG_SPEED_COPIES (firmware/include/rb_config.h) changes speed, never
results: the runtime built with its copies for the usual operators and
table shapes (the host default) and built without them (the firmware
image's -Os default) give the same outputs, statuses, activations and rule
strengths, bit for bit, on every test base and on environments from 0 to
50 obstacles, with hysteresis state carried from step to step."""
from __future__ import annotations

import random
import shutil
from pathlib import Path

import pytest

import enginelib as L

N_ENVS = 20000
BASES = {
    "marmot": L.ROOT / "knowledge" / "marmot",
    "product": L.ROOT / "tests" / "engine" / "bases" / "product",
    "lukasiewicz": L.ROOT / "tests" / "engine" / "bases" / "lukasiewicz",
    "stages": L.ROOT / "tests" / "engine" / "bases" / "stages",
    "wide": L.ROOT / "tests" / "engine" / "bases" / "wide",
    "marmot-clip": None,  # max with the second desirability form: its own copy
    "marmot-distance": None,  # centre distance, not clearance: the 2x2 map without the paper's constants
}


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, f"{path.name}: {old!r}"
    path.write_text(text.replace(old, new, 1))


def _base(name: str, tmp: Path) -> Path:
    if BASES[name] is not None:
        return BASES[name]
    kb_dir = tmp / name
    shutil.copytree(BASES["marmot"], kb_dir)
    if name == "marmot-clip":
        _edit(kb_dir / "rules.xml", '<blending desirability="scale"', '<blending desirability="clip"')
    else:
        _edit(kb_dir / "kb.xml", 'source="clearance"', 'source="distance"')
    return kb_dir


def _build(kb_dir: Path, out: Path, copies: int) -> Path:
    return L.build_driver(kb_dir, out, trace=True, defines=[f"RB_CFG_SPEED_COPIES={copies}"])


@pytest.mark.parametrize("name", sorted(BASES))
def test_speed_copies_change_no_output(name, tmp_path):
    kb_dir = _base(name, tmp_path)
    kb = L.load(kb_dir)
    if name == "marmot-clip":
        assert kb.desirability == "clip"
    rng = random.Random(20261212)
    lines = [L.env_line(L.random_env(rng, kb, rng.randint(0, 50), target=(i % 10 != 9)), kb) for i in range(N_ENVS)]
    fast = L.run_driver(_build(kb_dir, tmp_path / "copies", 1), lines, stateful=True)
    plain = L.run_driver(_build(kb_dir, tmp_path / "plain", 0), lines, stateful=True)
    assert len(fast) == len(plain) == N_ENVS
    fired = sum(1 for ln in plain if ln.split()[0] == "0")
    assert fired > N_ENVS // 2, "too few steps fired for the comparison to mean much"
    for i, (a, b) in enumerate(zip(fast, plain)):
        assert a == b, f"env {i}: with copies {a!r}, without {b!r}"


@pytest.mark.parametrize("name", ["marmot", "marmot-distance"])
def test_speed_copies_at_every_clearance_and_heading(name, tmp_path):
    """The maps' table steps (RB_CFG_MAP_STEPS) against the region search at
    every raw value: one obstacle at each sixteenth of a mm of clearance up
    to 1.1 m, then at each sixteenth of a degree over two turns either way
    at each distance knot and just past it, beside a fixed target."""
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
    fast = L.run_driver(_build(kb_dir, tmp_path / "copies", 1), lines)
    plain = L.run_driver(_build(kb_dir, tmp_path / "plain", 0), lines)
    assert len(fast) == len(plain) == len(lines)
    for line, a, b in zip(lines, fast, plain):
        assert a == b, f"{line}: with copies {a!r}, without {b!r}"
