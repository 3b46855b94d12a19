"""The default MARMOT's navigation knowledge (knowledge/marmot, issue 15;
docs/navigation.md) is tools/make_marmot_kb.py's output:
the script is where they are edited, so the committed files must be exactly
what it writes (a hand edit of the XML would be lost on the next run)."""
from __future__ import annotations

import re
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
    """docs/navigation.md, *Two layouts*: `--directions 16` writes a base
    robutt-gen accepts (it has no o_contact row, which round 7's slide
    guard first named regardless), with a program stack within the host's
    16 (back_off's trigger, written flat, needed 23)."""
    d = variant(tmp_path, "k16", NAV)
    res = subprocess.run([sys.executable, str(ROOT / "tools" / "make_marmot_kb.py"), "--directions", "16", str(d)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    res = robutt_gen("check", d)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "17 behaviours" in res.stdout, res.stdout
    res = robutt_gen("build", d, "-o", tmp_path / "gen")
    assert res.returncode == 0, res.stdout + res.stderr
    m = re.search(r"#define RB_KB_MAX_STACK (\d+)", (tmp_path / "gen" / "robutt_kb.h").read_text())
    assert m and int(m.group(1)) <= 16, m and m.group(0)
