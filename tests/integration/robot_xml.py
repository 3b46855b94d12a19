"""robot_xml.py - what the SocketCAN checks need from robot.xml, read
independently of the generator and of Robutt's C code:

  - wheel velocities of the three omniwheels in floating point (not the
    fixed-point firmware/src/rb_kin.c), to compare the RPDO target
    velocities on the bus with the kinematics of the crisp outputs that
    robutt-sim wrote (--out DIR, step-NNNNNN.xml);
  - the start-up SDO list each drive must get, in order
    (docs/robot-format.md, "The start-up list each drive gets");
  - the timing: control period, heartbeat and PDO timeouts.

Conventions (docs/robot-format.md): angles clockwise from the robot's front;
speed in mm/s along phy (deg), jog in deg/s clockwise; a negative speed is
taken as 0, as robutt-sim does. Wheel i at angle a, polarity p (+1 when a
positive drive velocity turns the robot clockwise):

    u_i = p K (-sin a * v_fwd + cos a * v_right + R * jog * pi / 180)

with v_fwd = speed cos phy, v_right = speed sin phy, R the centre distance
and K the drive units per mm/s of rim speed (gear * 60 / (2 pi r) for rpm).
All three scale together into +-floor(wheel_speed * K). Standard library only.
"""
import math
import xml.etree.ElementTree as ET
from typing import Dict, List, NamedTuple


class Wheel(NamedTuple):
    name: str
    angle_deg: float
    node_id: int
    polarity: int


class Sdo(NamedTuple):
    index: int
    sub: int
    size: int
    value: int


class Robot(NamedTuple):
    wheel_radius: float
    centre_distance: float
    gear_ratio: float
    velocity_unit: str
    encoder_counts: int
    wheel_speed: float
    wheels: List[Wheel]
    timing: Dict[str, int]      # control_period, environment_timeout (ms)
    canopen: Dict[str, int]     # pdo_timeout, heartbeat/drive_timeout, ... (ms)
    sdo_template: List[tuple]   # (index, sub, size, value, add_node_id)

    @property
    def k(self) -> float:
        """Drive units per mm/s of rim speed."""
        turns = 1.0 / (2.0 * math.pi * self.wheel_radius)       # wheel turns per mm
        if self.velocity_unit == "counts/s":
            return self.gear_ratio * self.encoder_counts * turns
        scale = {"rpm": 1.0, "0.1rpm": 10.0, "0.01rpm": 100.0}[self.velocity_unit]
        return self.gear_ratio * 60.0 * turns * scale

    @property
    def max_wheel_vel(self) -> int:
        return int(math.floor(self.wheel_speed * self.k))

    @property
    def node_ids(self) -> List[int]:
        return [w.node_id for w in self.wheels]

    def startup_sdos(self, node: int) -> List[Sdo]:
        """The expedited downloads the master must make to this drive."""
        return [Sdo(i, s, z, (v + node) if add else v) for i, s, z, v, add in self.sdo_template]


def _num(text: str) -> float:
    t = text.strip()
    return float(int(t, 16)) if t.lower().startswith("0x") else float(t)


def load_robot(path: str) -> Robot:
    root = ET.parse(path).getroot()

    def val(p):
        e = root.find(p)
        if e is None or e.text is None:
            raise ValueError(f"{path}: error: no <{p}>")
        return _num(e.text)

    def pdo(kind, comm, mapping):
        base = int(val(f"canopen/{kind}/cob_id"))
        maps = [(int(_num(m.findtext("index"))) << 16 | int(_num(m.findtext("subindex"))) << 8
                 | int(_num(m.findtext("bits")))) for m in root.findall(f"canopen/{kind}/map")]
        return ([(comm, 1, 4, 0x80000000 + base, True),
                 (comm, 2, 1, int(val(f"canopen/{kind}/transmission")), False),
                 (mapping, 0, 1, 0, False)]
                + [(mapping, k, 4, m, False) for k, m in enumerate(maps, 1)]
                + [(mapping, 0, 1, len(maps), False), (comm, 1, 4, base, True)])

    lost = {"pre-operational": 0, "no-change": 1, "stopped": 2}
    drive_lost = {"none": 0, "fault": 1, "disable-voltage": 2, "quick-stop": 3}
    sdo = [(0x1017, 0, 2, int(val("canopen/heartbeat/drive_period")), False),
           (0x1016, 1, 4, int(val("canopen/master_node_id")) << 16
            | int(val("canopen/heartbeat/master_timeout")), False),
           (0x1029, 1, 1, lost[root.findtext("canopen/heartbeat/on_master_lost/nmt").strip()], False),
           (0x6007, 0, 2, drive_lost[root.findtext("canopen/heartbeat/on_master_lost/drive").strip()], False)]
    sdo += pdo("rpdo", 0x1400, 0x1600) + pdo("tpdo", 0x1800, 0x1A00)
    for e in root.findall("canopen/startup/sdo"):
        sdo.append((int(_num(e.findtext("index"))), int(_num(e.findtext("subindex"))),
                    int(_num(e.findtext("size"))), int(_num(e.findtext("value"))), False))
    wheels = []
    for w in root.findall("wheels/wheel"):
        pos = w.findtext("positive", "clockwise").strip()
        wheels.append(Wheel(w.findtext("name").strip(), _num(w.findtext("angle")),
                            int(_num(w.findtext("node_id"))), 1 if pos == "clockwise" else -1))
    if len(wheels) != 3:
        raise ValueError(f"{path}: error: {len(wheels)} wheels, want 3")
    enc = root.findtext("drive/encoder_counts")
    co = {"pdo_timeout": int(val("canopen/pdo_timeout")),
          "drive_timeout": int(val("canopen/heartbeat/drive_timeout")),
          "drive_period": int(val("canopen/heartbeat/drive_period")),
          "master_period": int(val("canopen/heartbeat/master_period")),
          "master_node_id": int(val("canopen/master_node_id")),
          "boot_timeout": int(val("canopen/boot_timeout")),
          "enable_timeout": int(val("canopen/enable_timeout"))}
    return Robot(val("geometry/wheel_radius"), val("geometry/centre_distance"),
                 val("geometry/gear_ratio"), root.findtext("drive/velocity_unit").strip(),
                 int(_num(enc)) if enc else 0, val("limits/wheel_speed"), wheels,
                 {"control_period": int(val("timing/control_period")),
                  "environment_timeout": int(val("timing/environment_timeout"))}, co, sdo)


def wheel_velocities(robot: Robot, speed: float, phy_deg: float, jog: float) -> List[float]:
    """Unrounded drive velocities of the three wheels for one crisp command."""
    s = max(0.0, speed)
    fwd = s * math.cos(math.radians(phy_deg))
    right = s * math.sin(math.radians(phy_deg))
    spin = robot.centre_distance * math.radians(jog)
    u = []
    for w in robot.wheels:
        a = math.radians(w.angle_deg)
        u.append(w.polarity * robot.k * (-math.sin(a) * fwd + math.cos(a) * right + spin))
    top = max(abs(x) for x in u)
    lim = robot.max_wheel_vel
    if top > lim:
        u = [x * lim / top for x in u]
    return u
