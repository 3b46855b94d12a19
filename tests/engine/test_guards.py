"""Rule guards skip a rule only when it must be 0: a cell under a NOT is
never a guard (NOT 0 is 1), whatever its place in the AND."""
from __future__ import annotations

from pathlib import Path

import enginelib as L
from robutt_gen import pipeline, reference
from robutt_gen.diag import Diagnostics

RULES = """<?xml version="1.0"?>
<rules>
  <behaviour name="only">
    <rule>
      <speed>fast</speed><phy>N</phy><jog>zero</jog>
      <and><not><obstacle>close</obstacle></not><target>t_far</target><target>N</target></and>
    </rule>
  </behaviour>
</rules>
"""


def _base(tmp: Path) -> Path:
    import shutil
    kb = tmp / "kb"
    shutil.copytree(L.ROOT / "knowledge" / "marmot_paper", kb)  # its sets, by name
    (kb / "rules.xml").write_text(RULES)
    return kb


def test_a_negated_first_operand_is_not_a_guard(tmp_path):
    kb_dir = _base(tmp_path)
    kb, robot, fp = pipeline.load(kb_dir, Diagnostics())
    _files, t = pipeline.render_all(kb, robot, fp)
    rule = t.rules[0]
    close = next(i for i, c in enumerate(t.cells) if c["name"] == "obstacle:close")
    assert rule["guard"] != close, "the cell under <not> was taken as the rule's guard"
    # no obstacle: its cell is 0, NOT 0 is 1, so the rule fires and sets speed
    exe = L.build_driver(kb_dir, tmp_path / "build")
    env = [reference.Obj("target", 3000, 0, 5)]
    st, vals, ost, _act, _active, _rules = L.parse_line(L.run_driver(exe, [L.env_line(env, kb)])[0], kb)
    ref = reference.Evaluator(kb).evaluate(env)
    assert ref.fired["speed"] and ost[0] == 0
    assert abs(vals[0] - ref.values["speed"]) <= 1.0
