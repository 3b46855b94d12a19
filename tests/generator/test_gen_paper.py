"""The paper's own forms are accepted verbatim (Tampalini and Cassinis,
Table II: input sets with trapeze and untrapeze; Table III: a rule).
bases/paper holds them; this test first proves that the files really hold
the paper's text, then that they build and mean what the paper says."""
from __future__ import annotations

from genlib import PAPER, evaluate, robutt_gen

TABLE_II_HEAD = """<?xml version="1.0"?>
<robot_input>
  <distance>
    <close>
      <type>trapeze</type>
      <a>0</a>
      <b>0</b>
      <c>40</c>
      <d>70</d>
    </close>
"""
TABLE_II_N = """    <N>
      <type>untrapeze</type>
      <a>0</a>
      <b>45</b>
      <c>315</c>
      <d>360</d>
    </N>
"""
TABLE_III = """<rule>
  <speed>stop</speed>
  <jog>zero</jog>
  <phy>N</phy>
  <and>
    <target>close</target>
    <target>N</target>
  </and>
</rule>
"""


def test_files_hold_the_paper_text():
    inp = (PAPER / "robot_input.xml").read_text()
    assert inp.startswith(TABLE_II_HEAD)
    assert "  <heading>\n" + TABLE_II_N in inp
    assert TABLE_III in (PAPER / "rules.xml").read_text()
    out = (PAPER / "robot_output.xml").read_text()
    assert out.startswith('<?xml version="1.0"?>\n<robot_output>\n  <speed>\n    <stop>\n      <type>triangle</type>')


def test_paper_base_builds(tmp_path):
    res = robutt_gen("build", PAPER, "-o", tmp_path / "out")
    assert res.returncode == 0, res.stderr
    assert "error" not in res.stderr


def test_table_iii_rule_means_stop_heading_north(tmp_path):
    """Target at 20 mm dead ahead: close = 1 (shoulder 0..40), N = 1, so the
    rule fires at 1: speed stop (triangle -50, 0, 50: centroid 0), jog zero
    (centroid 0), phy N (centroid 0)."""
    out = evaluate(PAPER, [("target", 20, 0, 0)], tmp_path)
    assert out.status == "ok"
    assert out.value == {"speed": 0.0, "phy": 0.0, "jog": 0.0}
    # at 55 mm close is (70 - 55) / 30 = 0.5 and heading 337.5 gives N 0.5:
    # min = 0.5, the rule still alone: the same crisp outputs, not defaulted
    out = evaluate(PAPER, [("target", 55, 337.5, 0)], tmp_path)
    assert out.status == "ok" and out.value == {"speed": 0.0, "phy": 0.0, "jog": 0.0}


def test_section_iv_example_rule(tmp_path):
    """IF target N AND target far AND NOT obstacle N THEN speed mid ...
    Target far (600: far = 1, 300..500..700..900) at 0; obstacle at 90 (N 0):
    strength 1, speed = centroid of mid = trapeze(0, 200, 300, 500):
    area 300, moment (500^2 - 0)/2 - (500*200 + 0)/2 + (200^2 - 200^2)/6
    = 125000 - 50000 = 75000: 250. An obstacle straight ahead (N 1) makes
    NOT 0: nothing fires, the default stop."""
    out = evaluate(PAPER, [("target", 600, 0, 0), ("obstacle", 900, 90, 0)], tmp_path)
    assert out.value["speed"] == 250.0
    out = evaluate(PAPER, [("target", 600, 0, 0), ("obstacle", 900, 0, 0)], tmp_path)
    assert out.status == "defaulted" and out.value["speed"] == 0.0
