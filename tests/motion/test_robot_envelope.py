"""robot.xml <envelope> -> rb_envelope_cfg_t: values by hand, defaults, and
the file:line errors (classes checked against the KB's)."""
from __future__ import annotations

import math
import shutil
from pathlib import Path

from robutt_gen import robot
from robutt_gen.diag import Diagnostics

ROOT = Path(__file__).resolve().parents[2]
MARMOT = ROOT / "knowledge" / "marmot_paper"  # the paper's MARMOT: margin 50 mm, by hand


def edited(tmp_path: Path, old: str, new: str):
    text = (MARMOT / "robot.xml").read_text()
    assert old in text, old
    (tmp_path / "robot.xml").write_text(text.replace(old, new, 1))
    shutil.copy(MARMOT / "kb.xml", tmp_path / "kb.xml")
    d = Diagnostics()
    return robot.load_robot(tmp_path, d), d


def line_of(tmp_path: Path, needle: str) -> int:
    return next(i for i, t in enumerate((tmp_path / "robot.xml").read_text().splitlines(), 1) if needle in t)


def test_marmot_envelope_by_hand():
    d = Diagnostics()
    low = robot.lower(robot.load_robot(MARMOT, d))["envelope"]
    assert d.items == []
    assert low["enabled"] == 1
    assert low["classes"] == 0b10             # class 1 of kb.xml: obstacle
    assert low["brake"] == 160                # 1000 mm/s^2 (the ramp's) * 16 * 0.01 s
    assert low["brake2"] == 32000
    assert low["vmax"] == 45255               # ceil(sqrt(2) * 2000 * 16)
    # drift: 3 * 2828.43 mm/s * 2 pi rad/s * 0.01^2 s^2 = 5.3314 mm, plus
    # (wheel rounding + 4 LSB) * 0.01 s
    assert math.isclose(low["drift_mm"], 3 * 45255 / 16 * 2 * math.pi * 1e-4 + 0.00569, abs_tol=1e-3)
    assert low["reserve"] == math.ceil((250 + 50 + low["drift_mm"]) * 16) == 4886


def test_own_deceleration_and_off(tmp_path):
    rb, d = edited(tmp_path, "<enabled>true</enabled>", "<enabled>false</enabled>")
    assert rb is not None and robot.lower(rb)["envelope"]["enabled"] == 0
    rb, d = edited(tmp_path, "<margin>50</margin>", "<margin>50</margin>\n    <deceleration>500</deceleration>")
    assert rb is not None and d.items == []
    low = robot.lower(rb)["envelope"]
    assert (low["brake"], low["brake2"]) == (80, 16000)


def test_no_envelope_element_is_off(tmp_path):
    text = (MARMOT / "robot.xml").read_text()
    start, end = text.index("  <!-- the safety envelope"), text.index("</envelope>") + len("</envelope>\n")
    rb, d = edited(tmp_path, text[start:end], "")
    assert rb is not None and d.items == []
    low = robot.lower(rb)["envelope"]
    assert low["enabled"] == 0 and low["classes"] == 0


def test_unknown_class_is_a_file_line_error(tmp_path):
    rb, d = edited(tmp_path, "<obstacle_class>obstacle</obstacle_class>",
                   "<obstacle_class>obstacle</obstacle_class>\n    <obstacle_class>wall</obstacle_class>")
    assert rb is None
    line = line_of(tmp_path, "<obstacle_class>wall")
    assert any(str(x) == f"{tmp_path / 'robot.xml'}:{line}: error: envelope: obstacle class 'wall' is not a "
               "class of the knowledge base (its classes: target, obstacle)" for x in d.errors), d.items


def test_class_twice_and_faster_than_the_ramp(tmp_path):
    rb, d = edited(tmp_path, "<obstacle_class>obstacle</obstacle_class>",
                   "<obstacle_class>obstacle</obstacle_class>\n    <obstacle_class>obstacle</obstacle_class>")
    assert rb is None
    assert any("obstacle class 'obstacle' is listed twice (first at line" in str(x) for x in d.errors)
    rb, d = edited(tmp_path, "<margin>50</margin>", "<margin>50</margin>\n    <deceleration>2000</deceleration>")
    assert rb is not None
    assert any("envelope deceleration 2000 mm/s^2 is above the ramp's 1000" in str(x) for x in d.items)


def test_arithmetic_limit_is_an_error(tmp_path):
    rb, d = edited(tmp_path, "<margin>50</margin>", "<margin>50</margin>\n    <deceleration>900000</deceleration>")
    assert rb is None
    assert any("beyond the envelope's 32-bit arithmetic" in str(x) for x in d.errors), d.items


def test_schema_rejects_a_bad_envelope(tmp_path):
    rb, d = edited(tmp_path, "<margin>50</margin>", "<margin>-5</margin>")
    assert rb is None and d.errors
