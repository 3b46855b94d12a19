"""The default MARMOT's navigation knowledge (knowledge/marmot, issue 15;
docs/navigation.md) is tools/make_marmot_kb.py's output:
the script is where they are edited, so the committed files must be exactly
what it writes (a hand edit of the XML would be lost on the next run)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from genlib import ROOT, robutt_gen, variant

NAV = ROOT / "knowledge" / "marmot"


@pytest.mark.parametrize("name", ["robot_input.xml", "robot_output.xml", "rules.xml"])
def test_committed_files_are_the_scripts_output(tmp_path, name):
    res = subprocess.run([sys.executable, str(ROOT / "tools" / "make_marmot_kb.py"), str(tmp_path)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / name).read_text() == (NAV / name).read_text(), \
        f"{NAV}/{name} differs from tools/make_marmot_kb.py's output: run the script"


def test_the_base_compiles():
    res = robutt_gen("check", NAV)
    assert res.returncode == 0, res.stdout + res.stderr


def test_the_16_direction_layout_compiles(tmp_path):
    """docs/navigation.md, *Two layouts*: `--directions 16` with
    min_activation 0.13 in kb.xml is a base robutt-gen accepts (it has no
    o_contact row, which round 7's slide guard first named regardless)."""
    d = variant(tmp_path, "k16", NAV, subs=[("kb.xml", 'min_activation="0.104"', 'min_activation="0.13"')])
    res = subprocess.run([sys.executable, str(ROOT / "tools" / "make_marmot_kb.py"), "--directions", "16", str(d)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert 'min_activation="0.13"' in (d / "kb.xml").read_text()
    res = robutt_gen("check", d)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "16 behaviours" in res.stdout, res.stdout
