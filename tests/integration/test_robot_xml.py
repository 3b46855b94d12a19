"""robot_xml.py, the independent reading of robot.xml that the SocketCAN
checks compare the bus with: hand-computed kinematics and start-up list,
and agreement with the generator's table (build/gen/robutt_robot.c)."""
import math
import os
import re
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import robot_xml  # noqa: E402

ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
MARMOT = os.path.join(ROOT, "knowledge", "marmot", "robot.xml")
GEN = os.path.join(ROOT, os.environ.get("ROBUTT_BUILD", "build"), "gen", "robutt_robot.c")


@pytest.fixture(scope="module")
def robot():
    return robot_xml.load_robot(MARMOT)


def test_units_and_limits(robot):
    # K = gear 16 * 60 s/min / (2 pi * 50 mm) = 3.0557749 rpm per mm/s
    assert robot.k == pytest.approx(960.0 / (100.0 * math.pi))
    assert robot.max_wheel_vel == 4583          # floor(1500 * K), robot.xml's comment
    assert robot.timing["control_period"] == 10
    assert (robot.canopen["pdo_timeout"], robot.canopen["drive_timeout"]) == (30, 120)
    assert robot.node_ids == [1, 2, 3]


@pytest.mark.parametrize("speed,phy,jog,want", [
    (250.0, 90.0, 0.0, [250 * 3.0557749, -125 * 3.0557749, -125 * 3.0557749]),   # east: front wheel alone forward
    (250.0, 0.0, 0.0, [0.0, -216.506 * 3.0557749, 216.506 * 3.0557749]),         # ahead: 250 sin 60
    (0.0, 0.0, 90.0, [960.0, 960.0, 960.0]),                                     # docs/robot-format.md
    (-40.0, 45.0, 0.0, [0.0, 0.0, 0.0]),                                         # negative speed: 0
    (2000.0, 90.0, 0.0, [4583.0, -2291.5, -2291.5]),                             # scaled into 4583
])
def test_wheel_velocities_by_hand(robot, speed, phy, jog, want):
    got = robot_xml.wheel_velocities(robot, speed, phy, jog)
    assert got == pytest.approx(want, abs=0.01)


def test_startup_list_by_hand(robot):
    sdo = robot.startup_sdos(2)
    assert len(sdo) == 23
    assert sdo[0] == (0x1017, 0, 2, 50)
    assert sdo[1] == (0x1016, 1, 4, 0x007F0032)       # master 127, 50 ms
    assert sdo[2:4] == [(0x1029, 1, 1, 0), (0x6007, 0, 2, 3)]
    assert sdo[4] == (0x1400, 1, 4, 0x80000202)       # RPDO1 off, node 2
    assert sdo[7:9] == [(0x1600, 1, 4, 0x60400010), (0x1600, 2, 4, 0x60FF0020)]
    assert sdo[10] == (0x1400, 1, 4, 0x00000202)
    assert sdo[17] == (0x1800, 1, 4, 0x00000182)
    assert sdo[18:] == [(0x6060, 0, 1, 3), (0x6083, 0, 4, 5000), (0x6084, 0, 4, 5000),
                        (0x6085, 0, 4, 10000), (0x605A, 0, 2, 2)]


def test_startup_list_agrees_with_the_generated_table(robot):
    assert os.path.exists(GEN), f"{GEN} missing: make generate"
    gen = re.findall(r"\{ 0x([0-9A-Fa-f]+)u, 0x([0-9A-Fa-f]+)u, (\d)u, 0x([0-9A-Fa-f]+)u, (\d)u", open(GEN).read())
    gen = [(int(i, 16), int(s, 16), int(z), int(v, 16) + (1 if int(a) else 0)) for i, s, z, v, a in gen]
    assert gen == [tuple(e) for e in robot.startup_sdos(1)]
