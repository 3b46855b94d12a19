"""robot.xml -> model -> rb_robot_t: values, diagnostics, rendering.

Hand-computed figures for MARMOT (r = 50 mm, R = 200 mm, gear 16, rpm):
K = 16 * 60 / (2 pi 50) = 3.0557749 rpm per mm/s of rim speed.
"""
from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import pytest

from robutt_gen import render as render_mod, robot
from robutt_gen.diag import Diagnostics

ROOT = Path(__file__).resolve().parents[2]
MARMOT = ROOT / "knowledge" / "marmot"


def render_fn():
    env = render_mod.environment()  # the generator's own: its filters (c_string, c_comment) included

    def render(name, **ctx):
        return env.get_template(name).render(kb_name="marmot", fingerprint="0123456789abcdef" * 4,
                                             format_version=1, **ctx)
    return render


def load(kb_dir):
    d = Diagnostics()
    return robot.load_robot(kb_dir, d), d


def edited(tmp_path, old, new, count=1):
    text = (MARMOT / "robot.xml").read_text()
    assert old in text, old
    (tmp_path / "robot.xml").write_text(text.replace(old, new, count))
    return load(tmp_path)


def test_marmot_loads_without_diagnostics():
    rb, d = load(MARMOT)
    assert rb is not None and d.items == []
    assert [w.node_id for w in rb.wheels] == [1, 2, 3]
    assert math.isclose(rb.units_per_mm_s, 960 / (100 * math.pi))


def test_lowered_values_by_hand():
    rb, _ = load(MARMOT)
    low = robot.lower(rb)
    # 1500 mm/s * 3.0557749 = 4583.66 -> floor 4583
    assert low["max_wheel_vel"] == 4583
    # jog: R * pi/180 * K / 16 * 2^16 = 200 * 960 / 18000 * 4096 = 43690.67
    assert [w["inv"][2] for w in low["wheels"]] == [43691] * 3
    # front wheel: right coefficient K / 16 * 2^16 = 12516.457 -> 12516, fwd 0
    assert low["wheels"][0]["inv"][:2] == [0, 12516]
    # forward jog row: 1/3 deg/s per (960/90) rpm -> 16 * 90 / (3 * 960) = 0.5 in Q24
    assert low["fwd"][2] == [1 << 23] * 3
    assert low["max_speed"] == 2000 * 16 and low["max_jog"] == 360 * 16
    assert low["lin_accel"] == 8000 and low["lin_decel"] == 16000 and low["ang_accel"] == 2880
    assert (low["rpdo_cw_off"], low["rpdo_vel_off"], low["tpdo_sw_off"], low["tpdo_vel_off"]) == (0, 2, 0, 2)
    sdo = [(s["index"], s["subindex"], s["size"], s["value"]) for s in low["sdo"]]
    assert len(sdo) == 23
    assert sdo[0] == (0x1017, 0, 2, 50)
    assert sdo[1] == (0x1016, 1, 4, 0x007F0032)
    assert (0x6060, 0, 1, 3) in sdo
    assert low["sdo"][4]["add_node_id"] == 1 and sdo[4][3] == 0x80000200


def test_c_header_constants_match_the_generator():
    text = (ROOT / "firmware" / "include" / "rb_robot.h").read_text()

    def define(name):
        return int(re.search(rf"#define {name} (\d+)", text).group(1))
    assert define("RB_ROBOT_FORMAT_VERSION") == robot.ROBOT_FORMAT_VERSION
    assert define("RB_ROBOT_MAX_SDO") == robot.MAX_SDO
    assert define("RB_ROBOT_MAX_PDO_MAP") == robot.MAX_PDO_MAP
    assert define("RB_KIN_INV_SHIFT") == robot.INV_SHIFT
    assert define("RB_KIN_FWD_SHIFT") == robot.FWD_SHIFT


def test_render_is_deterministic_and_complete():
    rb, _ = load(MARMOT)
    a = robot.render_robot(rb, render_fn())
    b = robot.render_robot(rb, render_fn())
    assert a == b and sorted(a) == ["robutt_robot.c", "robutt_robot.h"]
    assert '#include "rb_robot.h"' in a["robutt_robot.h"]
    assert "extern const rb_robot_t rb_robot;" in a["robutt_robot.h"]
    assert "const rb_robot_t rb_robot = {" in a["robutt_robot.c"]
    assert ".fingerprint = 0x01234567u," in a["robutt_robot.c"]
    assert ".max_wheel_vel = 4583," in a["robutt_robot.c"]
    assert str(ROOT) not in a["robutt_robot.c"]  # no absolute paths


def test_display_name_is_relative_as_given(tmp_path, monkeypatch):
    shutil.copy(MARMOT / "robot.xml", tmp_path / "robot.xml")
    monkeypatch.chdir(tmp_path.parent)
    text = (tmp_path / "robot.xml").read_text().replace("<node_id>2</node_id>", "<node_id>1</node_id>")
    (tmp_path / "robot.xml").write_text(text)
    rb, d = load(Path(tmp_path.name))
    assert rb is None
    assert str(d.errors[0]).startswith(f"{tmp_path.name}/robot.xml:")


@pytest.mark.parametrize("old,new,needle", [
    ("<node_id>2</node_id>", "<node_id>1</node_id>", "node_id 1 is used by another wheel"),
    ("<node_id>3</node_id>", "<node_id>127</node_id>", "is the master's node id"),
    ("<angle>120</angle>", "<angle>0</angle>", "singular"),  # two wheels on one line of action
    ("<angle>240</angle>", "<angle>180</angle>", None),  # 0, 120, 180: odd, but it works
    ("<master_timeout>50</master_timeout>", "<master_timeout>20</master_timeout>", "must exceed master_period"),
    ("<pdo_timeout>30</pdo_timeout>", "<pdo_timeout>10</pdo_timeout>", "must exceed the TPDO interval"),
    ("<name>modes of operation: profile velocity</name><index>0x6060</index><subindex>0</subindex><size>1</size><value>3</value>",
     "<name>modes of operation</name><index>0x6060</index><subindex>0</subindex><size>1</size><value>1</value>",
     "must be 3 (profile velocity)"),
    ("<index>0x6083</index>", "<index>0x1017</index>", "is written by the generator"),
    ("<index>0x6084</index>", "<index>0x6083</index>", "is written twice"),
    ("<size>2</size><value>2</value>", "<size>1</size><value>300</value>", "does not fit in 1 byte"),
    ("<velocity_unit>rpm</velocity_unit>", "<velocity_unit>counts/s</velocity_unit>", "needs <encoder_counts>"),
    ("<index>0x60FF</index>", "<index>0x607A</index>", "rpdo maps 0x607A:0"),
    ("<cob_id>0x180</cob_id>", "<cob_id>0x580</cob_id>", "leaves the PDO range"),
    ("<bitrate>1000000</bitrate>", "<bitrate>999</bitrate>", "not a CiA 301 bit rate"),
    ("<environment_timeout>100</environment_timeout>", "<environment_timeout>5</environment_timeout>",
     "shorter than one control period"),
])
def test_semantic_errors_are_gathered_with_lines(tmp_path, old, new, needle):
    rb, d = edited(tmp_path, old, new)
    if needle is None:
        assert rb is not None and not d.errors
        return
    assert rb is None
    msgs = [str(e) for e in d.errors]
    assert any(needle in m for m in msgs), msgs
    assert all(re.match(r".*robot\.xml:[1-9]\d*: error: ", m) for m in msgs), msgs


def test_singular_geometry(tmp_path):
    text = (MARMOT / "robot.xml").read_text()
    text = text.replace("<angle>120</angle>", "<angle>0</angle>").replace("<angle>240</angle>", "<angle>180</angle>")
    (tmp_path / "robot.xml").write_text(text)
    rb, d = load(tmp_path)
    assert rb is None and any("singular" in str(e) for e in d.errors)


def test_bad_files_never_raise(tmp_path):
    (tmp_path / "robot.xml").write_text("<robot><name>x</name>")
    rb, d = load(tmp_path)
    assert rb is None and "malformed XML" in str(d.errors[0])
    (tmp_path / "robot.xml").write_text('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "b">]><robot/>')
    rb, d = load(tmp_path)
    assert rb is None and d.errors
    (tmp_path / "robot.xml").write_text("<robot><name>x</name></robot>")
    rb, d = load(tmp_path)
    assert rb is None and "schema:" in str(d.errors[0])
    rb, d = load(tmp_path / "missing")
    assert rb is None and "cannot read file" in str(d.errors[0])


def test_two_errors_are_both_reported(tmp_path):
    text = (MARMOT / "robot.xml").read_text()
    text = text.replace("<node_id>2</node_id>", "<node_id>1</node_id>").replace("<bitrate>1000000", "<bitrate>7")
    (tmp_path / "robot.xml").write_text(text)
    rb, d = load(tmp_path)
    assert rb is None and len(d.errors) == 2


# ---- issue 22: the robot description is the single source of truth -------------

WHEEL = """    <wheel>
      <name>{name}</name>
      <angle>{angle}</angle>
      <node_id>{node}</node_id>
      <positive>clockwise</positive>
    </wheel>
"""


@pytest.mark.parametrize("n", [2, 4, 6])
def test_unsupported_wheel_layout_is_a_plain_error(tmp_path, n):
    text = (MARMOT / "robot.xml").read_text()
    start, end = text.index("<wheels>\n") + len("<wheels>\n"), text.index("  </wheels>")
    wheels = "".join(WHEEL.format(name=f"w{k}", angle=360 * k // n, node=k + 1) for k in range(n))
    (tmp_path / "robot.xml").write_text(text[:start] + wheels + text[end:])
    rb, d = load(tmp_path)
    assert rb is None
    msgs = [str(e) for e in d.errors]
    line = text[:text.index("<wheels>")].count("\n") + 1
    assert msgs == [f"{tmp_path}/robot.xml:{line}: error: {n} <wheel> elements in <wheels>: Robutt drives three "
                    "omniwheels (a three-wheel holonomic base, one CiA 402 drive each), so robot.xml lists "
                    "exactly three"], msgs


def test_other_schema_errors_still_reported_beside_the_wheel_count(tmp_path):
    text = (MARMOT / "robot.xml").read_text()
    text = text.replace("  </wheels>", WHEEL.format(name="extra", angle=60, node=9) + "  </wheels>")
    text = text.replace("<gear_ratio>16</gear_ratio>", "<gear_ratio>-16</gear_ratio>")
    (tmp_path / "robot.xml").write_text(text)
    rb, d = load(tmp_path)
    msgs = [str(e) for e in d.errors]
    assert rb is None and len(msgs) == 2, msgs
    msgs.sort(key=lambda m: int(m.split(":")[1]))  # by line
    assert "schema: Element 'gear_ratio'" in msgs[0] and "4 <wheel> elements" in msgs[1]


@pytest.mark.parametrize("bitrate", [1000000, 250000])
def test_bitrate_goes_into_the_generated_header(tmp_path, bitrate):
    rb, d = edited(tmp_path, "<bitrate>1000000</bitrate>", f"<bitrate>{bitrate}</bitrate>")
    assert rb is not None, d.items
    files = robot.render_robot(rb, render_fn())
    assert f"#define RB_ROBOT_CAN_BITRATE {bitrate}u" in files["robutt_robot.h"].splitlines()


def test_bus_load_at_the_description_bit_rate(tmp_path):
    # per second: 100 SYNC (47 bits, 55 worst-case stuffed), 600 PDOs of 6
    # bytes (95, 115), 50 master + 60 drive heartbeats of 1 byte (55, 65):
    # 67750 and 81650 bit/s (tests/canopen's test_bus_load_figure: 678 and
    # 816 bits per 10 ms period)
    from robutt_gen import busload
    rb, _ = load(MARMOT)
    assert busload.bits_per_second(rb) == (67750, 81650)
    assert busload.report_lines(rb) == [
        "CAN bus load at 1000 kbit/s (robot.xml canopen/bitrate): SYNC, 3 RPDO1 and 3 TPDO1 every 10 ms, "
        "heartbeats every 20 ms (master) and 50 ms (drives)",
        "  6.8 % nominal (67750 bit/s), 8.2 % with worst-case bit stuffing (81650 bit/s)"]
    rb, _ = edited(tmp_path, "<bitrate>1000000</bitrate>", "<bitrate>125000</bitrate>")
    assert busload.report_lines(rb)[1] == "  54.2 % nominal (67750 bit/s), 65.3 % with worst-case bit stuffing (81650 bit/s)"
