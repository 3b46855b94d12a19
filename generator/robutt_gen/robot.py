"""The robot description (robot.xml): parse, validate, model, check, lower.

Stages like the knowledge base: xmlio.parse -> xmlio.validate(robot.xsd)
-> model (dataclasses) -> semantic checks (every problem gathered in the
Diagnostics as `file:line: error: ...`, nothing raised on bad input) ->
lowering to the fixed-point rb_robot_t of firmware/include/rb_robot.h ->
pure rendering (robot.h.j2 / robot.c.j2).

All trigonometry of the fixed wheel geometry is done here, exactly in
floating point, then rounded once, so the firmware needs no float.
Format reference: docs/robot-format.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from . import xmlio
from .diag import Diagnostics

ROBOT_FORMAT_VERSION = 2  # RB_ROBOT_FORMAT_VERSION in firmware/include/rb_robot.h
MAX_SDO = 40              # RB_ROBOT_MAX_SDO
MAX_PDO_MAP = 4           # RB_ROBOT_MAX_PDO_MAP
INV_SHIFT = 16            # RB_KIN_INV_SHIFT
FWD_SHIFT = 24            # RB_KIN_FWD_SHIFT
Q4 = 16

UNIT_SCALE = {"rpm": 1.0, "0.1rpm": 10.0, "0.01rpm": 100.0}
NMT_REACTION = {"pre-operational": 0, "no-change": 1, "stopped": 2}      # 0x1029 sub 1
DRIVE_REACTION = {"none": 0, "fault": 1, "disable-voltage": 2, "quick-stop": 3}  # 0x6007

# Objects the generator writes itself (from <heartbeat> and <rpdo>/<tpdo>);
# a <startup> entry must not set them a second time.
OWNED = [
    ((0x1016, 0x1016), "<heartbeat> (master_timeout)"),
    ((0x1017, 0x1017), "<heartbeat> (drive_period)"),
    ((0x1029, 0x1029), "<on_master_lost><nmt>"),
    ((0x6007, 0x6007), "<on_master_lost><drive>"),
    ((0x1400, 0x15FF), "<rpdo>"),
    ((0x1600, 0x17FF), "<rpdo>"),
    ((0x1800, 0x19FF), "<tpdo>"),
    ((0x1A00, 0x1BFF), "<tpdo>"),
]


@dataclass
class Wheel:
    name: str
    angle: float      # deg clockwise from the front
    node_id: int
    polarity: int     # +1 clockwise, -1 counterclockwise
    line: int


@dataclass
class PdoMap:
    name: str
    index: int
    subindex: int
    bits: int
    line: int


@dataclass
class Pdo:
    cob_base: int
    trans_type: int
    maps: list[PdoMap]
    line: int

    @property
    def dlc(self) -> int:
        return sum(m.bits for m in self.maps) // 8

    def offset(self, index: int, subindex: int = 0) -> int | None:
        off = 0
        for m in self.maps:
            if (m.index, m.subindex) == (index, subindex):
                return off
            off += m.bits // 8
        return None


@dataclass
class Sdo:
    name: str
    index: int
    subindex: int
    size: int
    value: int
    add_node_id: bool = False
    line: int = 0


@dataclass
class Envelope:
    """robot.xml <envelope> (rb_envelope.h): absent means off."""
    enabled: bool = False
    robot_radius: float = 0.0
    margin: float = 0.0
    deceleration: float | None = None   # None: the ramp's (limits/deceleration)
    classes: list[tuple[str, int]] = field(default_factory=list)  # (class name, line)
    line: int = 0
    present: bool = False


@dataclass
class Robot:
    file: str
    name: str
    wheel_radius: float
    centre_distance: float
    gear_ratio: float
    wheels: list[Wheel]
    velocity_unit: str
    encoder_counts: int | None
    wheel_speed: float
    speed: float
    jog: float
    acceleration: float
    deceleration: float
    angular_acceleration: float
    control_period: int
    environment_timeout: int
    bitrate: int
    master_node_id: int
    master_hb: int
    master_hb_timeout: int
    drive_hb: int
    drive_hb_timeout: int
    nmt_reaction: str
    drive_reaction: str
    sdo_timeout: int
    sdo_retries: int
    boot_timeout: int
    enable_timeout: int
    pdo_timeout: int
    fault_reset: str
    rpdo: Pdo
    tpdo: Pdo
    startup: list[Sdo]
    lines: dict[str, int] = field(default_factory=dict)
    envelope: Envelope = field(default_factory=Envelope)
    kb_classes: list[str] = field(default_factory=list)  # the KB's classes, in index order

    # ---- derived quantities (exact, float) --------------------------------
    @property
    def units_per_mm_s(self) -> float:
        """Drive velocity units per mm/s of rim speed."""
        per_rev = 2.0 * math.pi * self.wheel_radius  # mm of rim per wheel turn
        if self.velocity_unit == "counts/s":
            return self.gear_ratio * float(self.encoder_counts or 0) / per_rev
        return self.gear_ratio * 60.0 / per_rev * UNIT_SCALE[self.velocity_unit]

    def matrix(self) -> list[list[float]]:
        """Drive units per (mm/s fwd, mm/s right, deg/s jog), one row per wheel."""
        k = self.units_per_mm_s
        rows = []
        for w in self.wheels:
            a = math.radians(w.angle)
            rows.append([w.polarity * k * -math.sin(a), w.polarity * k * math.cos(a),
                         w.polarity * k * self.centre_distance * math.pi / 180.0])
        return rows

    def sdo_list(self) -> list[Sdo]:
        """The full start-up list every drive gets, in order."""
        out = [
            Sdo("producer heartbeat time", 0x1017, 0, 2, self.drive_hb),
            Sdo("consumer heartbeat: master", 0x1016, 1, 4,
                (self.master_node_id << 16) | self.master_hb_timeout),
            Sdo("error behaviour: communication", 0x1029, 1, 1, NMT_REACTION[self.nmt_reaction]),
            Sdo("abort connection option", 0x6007, 0, 2, DRIVE_REACTION[self.drive_reaction]),
        ]
        for pdo, comm, mapping in ((self.rpdo, 0x1400, 0x1600), (self.tpdo, 0x1800, 0x1A00)):
            kind = "RPDO1" if comm == 0x1400 else "TPDO1"
            out.append(Sdo(f"{kind} COB-ID: disable", comm, 1, 4, 0x80000000 | pdo.cob_base, True))
            out.append(Sdo(f"{kind} transmission type", comm, 2, 1, pdo.trans_type))
            out.append(Sdo(f"{kind} mapping: clear", mapping, 0, 1, 0))
            for i, m in enumerate(pdo.maps, 1):
                out.append(Sdo(f"{kind} mapping {i}: {m.name}", mapping, i, 4,
                               (m.index << 16) | (m.subindex << 8) | m.bits))
            out.append(Sdo(f"{kind} mapping: count", mapping, 0, 1, len(pdo.maps)))
            out.append(Sdo(f"{kind} COB-ID: enable", comm, 1, 4, pdo.cob_base, True))
        out.extend(self.startup)
        return out


# ---- parsing ---------------------------------------------------------------

def _int(text: str | None) -> int:
    t = (text or "").strip()
    return int(t, 16) if t.lower().startswith("0x") else int(t)


class _Reader:
    """Typed access to a schema-valid tree (so lookups cannot fail)."""

    def __init__(self, display: str, diags: Diagnostics):
        self.display = display
        self.diags = diags

    def num(self, el, path: str) -> float:
        e = el.find(path)
        v = xmlio.number(e.text, self.diags, self.display, e.sourceline, path)
        return 0.0 if v is None else v

    def int(self, el, path: str) -> int:
        return _int(el.find(path).text)

    def text(self, el, path: str) -> str:
        return (el.find(path).text or "").strip()

    def line(self, el, path: str) -> int:
        return el.find(path).sourceline


def _pdo(r: _Reader, el) -> Pdo:
    maps = [PdoMap(r.text(m, "name"), r.int(m, "index"), r.int(m, "subindex"), r.int(m, "bits"),
                   m.sourceline) for m in el.findall("map")]
    return Pdo(r.int(el, "cob_id"), r.int(el, "transmission"), maps, el.sourceline)


def _build(root, display: str, diags: Diagnostics) -> Robot:
    r = _Reader(display, diags)
    co = root.find("canopen")
    hb = co.find("heartbeat")
    wheels = []
    for w in root.find("wheels").findall("wheel"):
        wheels.append(Wheel(r.text(w, "name"), r.num(w, "angle"), r.int(w, "node_id"),
                            1 if r.text(w, "positive") == "clockwise" else -1, w.sourceline))
    enc = root.find("drive/encoder_counts")
    startup = [Sdo(r.text(s, "name"), r.int(s, "index"), r.int(s, "subindex"), r.int(s, "size"),
                   r.int(s, "value"), False, s.sourceline) for s in co.find("startup").findall("sdo")]
    lines = {}
    for path in ("geometry/wheel_radius", "geometry/centre_distance", "geometry/gear_ratio",
                 "drive/velocity_unit", "limits/wheel_speed", "limits/speed", "limits/jog",
                 "limits/acceleration", "limits/deceleration", "limits/angular_acceleration",
                 "timing/control_period", "timing/environment_timeout", "canopen/master_node_id",
                 "canopen/heartbeat/master_period", "canopen/heartbeat/master_timeout",
                 "canopen/heartbeat/drive_period", "canopen/heartbeat/drive_timeout",
                 "canopen/sdo_timeout", "canopen/boot_timeout", "canopen/enable_timeout",
                 "canopen/pdo_timeout", "canopen/startup", "canopen/bitrate", "wheels"):
        lines[path] = r.line(root, path)
    env = Envelope()
    ev = root.find("envelope")
    if ev is not None:
        dec = ev.find("deceleration")
        env = Envelope(enabled=r.text(ev, "enabled") in ("true", "1"),
                       robot_radius=r.num(ev, "robot_radius"), margin=r.num(ev, "margin"),
                       deceleration=None if dec is None else r.num(ev, "deceleration"),
                       classes=[((c.text or "").strip(), c.sourceline) for c in ev.findall("obstacle_class")],
                       line=ev.sourceline, present=True)
        for path in ("robot_radius", "margin", "deceleration"):
            if ev.find(path) is not None:
                lines["envelope/" + path] = r.line(ev, path)
    return Robot(
        envelope=env,
        file=display, name=r.text(root, "name"),
        wheel_radius=r.num(root, "geometry/wheel_radius"),
        centre_distance=r.num(root, "geometry/centre_distance"),
        gear_ratio=r.num(root, "geometry/gear_ratio"),
        wheels=wheels,
        velocity_unit=r.text(root, "drive/velocity_unit"),
        encoder_counts=_int(enc.text) if enc is not None else None,
        wheel_speed=r.num(root, "limits/wheel_speed"), speed=r.num(root, "limits/speed"),
        jog=r.num(root, "limits/jog"), acceleration=r.num(root, "limits/acceleration"),
        deceleration=r.num(root, "limits/deceleration"),
        angular_acceleration=r.num(root, "limits/angular_acceleration"),
        control_period=r.int(root, "timing/control_period"),
        environment_timeout=r.int(root, "timing/environment_timeout"),
        bitrate=r.int(co, "bitrate"), master_node_id=r.int(co, "master_node_id"),
        master_hb=r.int(hb, "master_period"), master_hb_timeout=r.int(hb, "master_timeout"),
        drive_hb=r.int(hb, "drive_period"), drive_hb_timeout=r.int(hb, "drive_timeout"),
        nmt_reaction=r.text(hb, "on_master_lost/nmt"), drive_reaction=r.text(hb, "on_master_lost/drive"),
        sdo_timeout=r.int(co, "sdo_timeout"), sdo_retries=r.int(co, "sdo_retries"),
        boot_timeout=r.int(co, "boot_timeout"), enable_timeout=r.int(co, "enable_timeout"),
        pdo_timeout=r.int(co, "pdo_timeout"), fault_reset=r.text(co, "fault_reset"),
        rpdo=_pdo(r, co.find("rpdo")), tpdo=_pdo(r, co.find("tpdo")),
        startup=startup, lines=lines,
    )


# ---- semantic checks -----------------------------------------------------------

def _check_pdo(rb: Robot, pdo: Pdo, kind: str, diags: Diagnostics) -> None:
    f = rb.file
    lo, hi = min(w.node_id for w in rb.wheels), max(w.node_id for w in rb.wheels)
    if pdo.cob_base + lo < 0x181 or pdo.cob_base + hi > 0x57F:
        diags.error(f, pdo.line, f"{kind} cob_id 0x{pdo.cob_base:X} + node ids {lo}..{hi} leaves "
                    "the PDO range 0x181..0x57F (it would collide with NMT, SYNC, EMCY, SDO or heartbeat)")
    if pdo.cob_base & 0x7F:
        diags.warning(f, pdo.line, f"{kind} cob_id 0x{pdo.cob_base:X} is not a multiple of 0x80; "
                      "CiA 301 defaults are 0x180/0x200/0x280/...")
    if sum(m.bits for m in pdo.maps) > 64:
        diags.error(f, pdo.line, f"{kind} maps {sum(m.bits for m in pdo.maps)} bits; a classic CAN frame holds 64")
    seen = set()
    for m in pdo.maps:
        key = (m.index, m.subindex)
        if key in seen:
            diags.error(f, m.line, f"{kind} maps 0x{m.index:04X}:{m.subindex} twice")
        seen.add(key)
        if m.index > 0xFFFF or m.subindex > 0xFF:
            diags.error(f, m.line, f"{kind} object 0x{m.index:X}:{m.subindex} is not a valid index:subindex")
    if kind == "rpdo":
        need = {(0x6040, 0): 16, (0x60FF, 0): 32}
        if not (pdo.trans_type <= 240 or pdo.trans_type >= 254):
            diags.error(f, pdo.line, f"rpdo transmission {pdo.trans_type} is reserved (use 0..240, 254 or 255)")
        for m in pdo.maps:
            if (m.index, m.subindex) not in need:
                diags.error(f, m.line, f"rpdo maps 0x{m.index:04X}:{m.subindex}; the master only fills "
                            "0x6040:0 controlword and 0x60FF:0 target velocity")
    else:
        need = {(0x6041, 0): 16}
        if not 1 <= pdo.trans_type <= 240:
            diags.error(f, pdo.line, f"tpdo transmission {pdo.trans_type}: the master supervises TPDO1 "
                        "per SYNC, so it must be synchronous (1..240)")
        elif rb.pdo_timeout <= pdo.trans_type * rb.control_period:
            diags.error(f, rb.lines["canopen/pdo_timeout"], f"pdo_timeout {rb.pdo_timeout} ms must exceed "
                        f"the TPDO interval {pdo.trans_type * rb.control_period} ms")
        for m in pdo.maps:
            if (m.index, m.subindex) == (0x606C, 0) and m.bits != 32:
                diags.error(f, m.line, "tpdo maps 0x606C velocity actual with "
                            f"{m.bits} bits; it is an INTEGER32")
    for key, bits in need.items():
        got = [m for m in pdo.maps if (m.index, m.subindex) == key]
        if not got:
            diags.error(f, pdo.line, f"{kind} must map 0x{key[0]:04X}:{key[1]} ({bits} bits)")
        elif got[0].bits != bits:
            diags.error(f, got[0].line, f"{kind} maps 0x{key[0]:04X}:{key[1]} with {got[0].bits} bits; it has {bits}")


def _check(rb: Robot, diags: Diagnostics) -> None:
    f, L = rb.file, rb.lines
    ids = [w.node_id for w in rb.wheels]
    for i, w in enumerate(rb.wheels):
        if w.node_id in ids[:i]:
            diags.error(f, w.line, f"wheel '{w.name}': node_id {w.node_id} is used by another wheel")
        if w.node_id == rb.master_node_id:
            diags.error(f, w.line, f"wheel '{w.name}': node_id {w.node_id} is the master's node id")
        if not -360.0 <= w.angle <= 360.0:
            diags.error(f, w.line, f"wheel '{w.name}': angle {w.angle:g} deg outside -360..360")
    names = [w.name for w in rb.wheels]
    for i, w in enumerate(rb.wheels):
        if w.name in names[:i]:
            diags.error(f, w.line, f"wheel name '{w.name}' is used twice")
        elif w.name.upper() in (n.upper() for n in names[:i]):
            other = next(n for n in names[:i] if n.upper() == w.name.upper())
            diags.error(f, w.line, f"wheel '{w.name}' and '{other}' are one name in C "
                        f"(RB_ROBOT_WHEEL_{w.name.upper()}): names must differ in more than case")
    if rb.velocity_unit == "counts/s" and not rb.encoder_counts:
        diags.error(f, L["drive/velocity_unit"], "velocity_unit counts/s needs <encoder_counts> "
                    "(counts per motor turn)")
    if rb.velocity_unit != "counts/s" and rb.encoder_counts:
        diags.warning(f, L["drive/velocity_unit"], "<encoder_counts> is only used with counts/s")
    # geometry: the 3x3 map must be invertible (wheels not all on one line of action)
    m = rb.matrix()
    det = _det(m)
    scale = max(abs(x) for row in m for x in row) ** 3 if m else 0.0
    if scale == 0.0 or abs(det) < 1e-6 * scale:
        diags.error(f, L["wheels"], "the wheel angles do not span the plane: the kinematics matrix is "
                    "singular (use three distinct angles, e.g. 0, 120, 240)")
    # limits and fixed-point ranges
    k = rb.units_per_mm_s
    if rb.wheel_speed * k < 1.0:
        diags.error(f, L["limits/wheel_speed"], f"wheel_speed {rb.wheel_speed:g} mm/s is below one drive unit")
    if rb.wheel_speed * k >= 2 ** 30:
        diags.error(f, L["limits/wheel_speed"], f"wheel_speed {rb.wheel_speed:g} mm/s is "
                    f"{rb.wheel_speed * k:.0f} drive units, beyond the 2^30 the runtime allows")
    if rb.speed * Q4 >= 2 ** 20:
        diags.error(f, L["limits/speed"], f"speed {rb.speed:g} mm/s: the runtime allows up to 65535 mm/s")
    if rb.jog * Q4 >= 2 ** 20:
        diags.error(f, L["limits/jog"], f"jog {rb.jog:g} deg/s: the runtime allows up to 65535 deg/s")
    for path, v in (("limits/acceleration", rb.acceleration), ("limits/deceleration", rb.deceleration),
                    ("limits/angular_acceleration", rb.angular_acceleration)):
        if v * Q4 >= 2 ** 24:
            diags.error(f, L[path], f"{path.split('/')[1]} {v:g} is beyond 1048575 per s^2")
        elif round(v * Q4) * rb.control_period // 1000 < 1:
            diags.error(f, L[path], f"{path.split('/')[1]} {v:g} per s^2 is below one Q4 step per "
                        f"control period: the ramp would never move")
    if rb.deceleration < rb.acceleration:
        diags.warning(f, L["limits/deceleration"], "deceleration is lower than acceleration: the robot "
                      "then brakes more gently than it starts")
    # timing
    if rb.control_period > 1000:
        diags.error(f, L["timing/control_period"], "control_period above 1000 ms")
    if rb.environment_timeout < rb.control_period:
        diags.error(f, L["timing/environment_timeout"], "environment_timeout is shorter than one control period")
    if rb.master_hb_timeout <= rb.master_hb:
        diags.error(f, L["canopen/heartbeat/master_timeout"], f"master_timeout {rb.master_hb_timeout} ms "
                    f"must exceed master_period {rb.master_hb} ms, or the drives stop on jitter")
    if rb.drive_hb_timeout <= rb.drive_hb:
        diags.error(f, L["canopen/heartbeat/drive_timeout"], f"drive_timeout {rb.drive_hb_timeout} ms "
                    f"must exceed drive_period {rb.drive_hb} ms")
    for path, v in (("canopen/sdo_timeout", rb.sdo_timeout), ("canopen/pdo_timeout", rb.pdo_timeout)):
        if v < rb.control_period:
            diags.error(f, L[path], f"{path.split('/')[1]} {v} ms is shorter than the control period")
    if rb.enable_timeout < 4 * rb.control_period:
        diags.error(f, L["canopen/enable_timeout"], "enable_timeout must allow the four CiA 402 "
                    f"steps: at least {4 * rb.control_period} ms")
    if rb.bitrate not in (10000, 20000, 50000, 125000, 250000, 500000, 800000, 1000000):
        diags.error(f, L["canopen/bitrate"], f"bitrate {rb.bitrate} is not a CiA 301 bit rate")
    # process data
    _check_pdo(rb, rb.rpdo, "rpdo", diags)
    _check_pdo(rb, rb.tpdo, "tpdo", diags)
    if rb.rpdo.cob_base == rb.tpdo.cob_base:
        diags.error(f, rb.tpdo.line, "rpdo and tpdo use the same cob_id")
    # start-up SDOs
    seen = {}
    mode = None
    for s in rb.startup:
        where = f"sdo '{s.name}' 0x{s.index:04X}:{s.subindex}"
        if s.index > 0xFFFF or s.subindex > 0xFF:
            diags.error(f, s.line, f"{where}: not a valid index:subindex")
            continue
        if s.value >= 1 << (8 * s.size):
            diags.error(f, s.line, f"{where}: value {s.value} does not fit in {s.size} byte(s)")
        for (lo, hi), owner in OWNED:
            if lo <= s.index <= hi:
                diags.error(f, s.line, f"{where} is written by the generator from {owner}; "
                            "set it there, not in <startup>")
        key = (s.index, s.subindex)
        if key in seen:
            diags.error(f, s.line, f"{where} is written twice (first at line {seen[key]})")
        seen[key] = s.line
        if key == (0x6060, 0):
            mode = s
    if mode is None:
        diags.error(f, L["canopen/startup"], "<startup> must set 0x6060:0 modes of operation = 3 "
                    "(profile velocity): the master sends 0x60FF target velocity")
    elif mode.value != 3 or mode.size != 1:
        diags.error(f, mode.line, "0x6060:0 modes of operation must be 3 (profile velocity), size 1")
    n = len(rb.sdo_list())
    if n > MAX_SDO:
        diags.error(f, L["canopen/startup"], f"the start-up list has {n} SDOs with the PDO mapping; "
                    f"the runtime holds {MAX_SDO}")
    _check_envelope(rb, diags)
    if not diags.errors:
        try:
            low = lower(rb)
        except (ValueError, ZeroDivisionError) as exc:
            diags.error(f, L["wheels"], f"the geometry does not fit the fixed-point tables: {exc}")
        else:
            # rb_kin.c scales wheel values by a Q30 factor in 64 bits: the
            # largest wheel value any accepted command can give must stay < 2^31
            for w in low["wheels"]:
                worst = (abs(w["inv"][0]) + abs(w["inv"][1])) * low["max_speed"] + abs(w["inv"][2]) * low["max_jog"]
                if worst >= 2 ** (31 + INV_SHIFT):
                    diags.error(f, L["limits/speed"], f"wheel '{w['name']}': speed and jog limits allow "
                                f"{worst >> INV_SHIFT} drive units, beyond 2^31; lower <speed> or <jog>")


def _check_envelope(rb: Robot, diags: Diagnostics) -> None:
    ev, f = rb.envelope, rb.file
    if not ev.present:
        return
    seen: dict[str, int] = {}
    for name, line in ev.classes:
        if name in seen:
            diags.error(f, line, f"envelope: obstacle class '{name}' is listed twice (first at line {seen[name]})")
            continue
        seen[name] = line
        if rb.kb_classes and name not in rb.kb_classes:
            diags.error(f, line, f"envelope: obstacle class '{name}' is not a class of the knowledge base "
                        f"(its classes: {', '.join(rb.kb_classes)})")
    dec = ev.deceleration if ev.deceleration is not None else rb.deceleration
    if ev.deceleration is not None and ev.deceleration > rb.deceleration:
        diags.warning(f, rb.lines["envelope/deceleration"], f"envelope deceleration {ev.deceleration:g} mm/s^2 "
                      f"is above the ramp's {rb.deceleration:g}: the ramp itself never brakes that hard")
    if round(dec * Q4) * rb.control_period // 1000 < 1:
        diags.error(f, rb.lines.get("envelope/deceleration", ev.line), f"envelope deceleration {dec:g} mm/s^2 "
                    "is below one Q4 step per control period")
        return
    if diags.errors:
        return  # the arithmetic below needs a geometry that checked clean
    try:
        low = lower_envelope(rb)
    except (ValueError, ZeroDivisionError):
        return  # reported by the geometry checks
    vr = low["vmax"] + 64
    vr = vr + vr // 8192 + 2
    k, a = low["brake"], low["brake2"]
    if vr * vr + 4 * k * vr + k * k + 2 * a >= 2 ** 32:
        diags.error(f, rb.lines.get("envelope/deceleration", ev.line), "envelope: speed limit "
                    f"{rb.speed:g} mm/s with deceleration {dec:g} mm/s^2 is beyond the envelope's 32-bit "
                    "arithmetic (keep (sqrt(2) speed + 2 deceleration * period)^2 below 2^32 in Q4)")
    if low["reserve"] >= 2 ** 24:
        diags.error(f, rb.lines["envelope/robot_radius"], "envelope: robot_radius + margin above 1 km")


def lower_envelope(rb: Robot) -> dict:
    """rb_envelope_cfg_t: each value rounded towards the safe side."""
    ev = rb.envelope
    if not ev.present:
        return dict(enabled=0, classes=0, reserve=0, brake=1, brake2=2,
                    vmax=int(math.ceil(math.sqrt(2.0) * round(rb.speed * Q4))), drift_mm=0.0,
                    radius_mm=0.0, margin_mm=0.0, decel_mm=rb.deceleration, class_names=[])
    dec = ev.deceleration if ev.deceleration is not None else rb.deceleration
    dec_q = int(round(dec * Q4))
    t = rb.control_period / 1000.0
    vmax = int(math.ceil(math.sqrt(2.0) * round(rb.speed * Q4)))
    # drift in one control period that the robot-frame caps cannot see: the
    # frame turns by up to 3 periods of the jog limit between the snapshot
    # and the end of the period the command acts in, plus the rounding of
    # the wheel velocities (half a drive unit each) and of the caps
    inv = _inverse(rb.matrix())
    wheel_err = math.hypot(sum(abs(c) for c in inv[0]), sum(abs(c) for c in inv[1])) * 0.5
    drift = 3.0 * (vmax / Q4) * math.radians(rb.jog) * t * t + (wheel_err + 4.0 / Q4) * t
    mask = 0  # a uint32_t: kb.xsd allows 16 classes, rb_envelope.c stops a build with more than 32
    for name, _line in ev.classes:
        if name in rb.kb_classes:
            mask |= 1 << rb.kb_classes.index(name)
    return dict(enabled=int(ev.enabled), classes=mask,
                reserve=int(math.ceil((ev.robot_radius + ev.margin + drift) * Q4)),
                brake=-((-dec_q * rb.control_period) // 1000), brake2=2 * dec_q, vmax=vmax,
                drift_mm=drift, radius_mm=ev.robot_radius, margin_mm=ev.margin, decel_mm=dec,
                class_names=[n for n, _ in ev.classes])


def _det(m) -> float:
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def _inverse(m):
    d = _det(m)
    c = [[0.0] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(3):
            a = [[m[r][s] for s in range(3) if s != j] for r in range(3) if r != i]
            c[i][j] = ((-1) ** (i + j)) * (a[0][0] * a[1][1] - a[0][1] * a[1][0])
    return [[c[j][i] / d for j in range(3)] for i in range(3)]  # adjugate / det


def kb_class_names(kb_dir: Path) -> list[str]:
    """The classes of kb_dir/kb.xml in index order (for a robot checked
    without the knowledge compiler, e.g. tests/motion/render_robot.py)."""
    root = xmlio.parse(Path(kb_dir) / "kb.xml", Diagnostics(), str(Path(kb_dir) / "kb.xml"))
    if root is None or root.find("classes") is None:
        return []
    return [c.get("name") for c in root.find("classes") if isinstance(c.tag, str) and c.get("name")]


N_WHEELS = 3  # RB_ROBOT_N_WHEELS: the kinematics and the CANopen master drive three


def _validate(root, diags: Diagnostics, display: str) -> bool:
    """XSD validation, with a plain word for a wheel count the schema
    refuses: lxml's "Element 'wheel': This element is not expected" does not
    tell a user that only three omniwheels are supported."""
    wheels = root.find("wheels")
    n = len(wheels.findall("wheel")) if wheels is not None else N_WHEELS
    if n == N_WHEELS:
        return xmlio.validate(root, "robot.xsd", diags, display)
    diags.error(display, wheels.sourceline,
                f"{n} <wheel> elements in <wheels>: Robutt drives three omniwheels (a three-wheel holonomic "
                f"base, one CiA 402 drive each), so robot.xml lists exactly three")
    schema = Diagnostics()
    if not xmlio.validate(root, "robot.xsd", schema, display):
        for e in schema.errors:  # the rest of what the schema says, but the count again
            if not e.message.startswith(("schema: Element 'wheel': This element is not expected",
                                         "schema: Element 'wheels': Missing child element")):
                diags.error(e.file, e.line, e.message)
    return False


def load_robot(kb_dir: Path, diags: Diagnostics, name: str = "robot.xml",
               classes: list[str] | None = None) -> "Robot | None":
    """Parse, validate, model and check kb_dir/NAME (kb.xml's <robot file>).
    None if any error.
    classes: the KB's object classes in index order (read from kb.xml when
    not given); the envelope's obstacle classes are checked against them."""
    path = Path(kb_dir) / name
    display = str(path)
    before = len(diags.errors)
    root = xmlio.parse(path, diags, display)
    if root is None:
        return None
    if not _validate(root, diags, display):
        return None
    try:
        rb = _build(root, display, diags)
        rb.kb_classes = list(classes) if classes is not None else kb_class_names(kb_dir)
    except (ValueError, AttributeError) as exc:  # schema-valid input cannot get here
        diags.error(display, root.sourceline, f"cannot read the robot description: {exc}")
        return None
    if len(diags.errors) > before:
        return None
    _check(rb, diags)
    return None if len(diags.errors) > before else rb


# ---- lowering and rendering ----------------------------------------------------

def _fix(x: float, shift: int, what: str) -> int:
    v = round(x * (1 << shift))
    if not -(2 ** 31) < v < 2 ** 31:
        raise ValueError(f"{what} = {x!r} does not fit in Q{shift}")
    return v


def lower(rb: Robot) -> dict:
    """The rb_robot_t initialiser as plain numbers (also used by the tests)."""
    m = rb.matrix()
    inv = _inverse(m)  # (fwd mm/s, right mm/s, jog deg/s) per drive unit
    wheels = []
    for w, row in zip(rb.wheels, m):
        # wheel_vel = coef * (Q4 value) >> 16  ->  coef = row / 16 * 2^16
        wheels.append(dict(name=w.name, node_id=w.node_id, polarity=w.polarity,
                           angle=int(round(w.angle)),
                           inv=[_fix(c / Q4, INV_SHIFT, f"wheel {w.name} coefficient") for c in row]))
    fwd = [[_fix(c * Q4, FWD_SHIFT, "forward coefficient") for c in r] for r in inv]
    sdos = rb.sdo_list()

    def pdo(p: Pdo) -> dict:
        return dict(cob_base=p.cob_base, n_map=len(p.maps), dlc=p.dlc, trans_type=p.trans_type,
                    maps=[dict(index=x.index, subindex=x.subindex, bits=x.bits, name=x.name) for x in p.maps])

    vel_off = rb.tpdo.offset(0x606C)
    return dict(
        name=rb.name, wheels=wheels, fwd=fwd,
        max_wheel_vel=int(math.floor(rb.wheel_speed * rb.units_per_mm_s)),
        max_speed=int(round(rb.speed * Q4)), max_jog=int(round(rb.jog * Q4)),
        lin_accel=int(round(rb.acceleration * Q4)), lin_decel=int(round(rb.deceleration * Q4)),
        ang_accel=int(round(rb.angular_acceleration * Q4)),
        control_period_ms=rb.control_period, master_hb_ms=rb.master_hb, drive_hb_ms=rb.drive_hb,
        drive_hb_timeout_ms=rb.drive_hb_timeout, master_hb_timeout_ms=rb.master_hb_timeout,
        sdo_timeout_ms=rb.sdo_timeout, sdo_retries=rb.sdo_retries, master_node_id=rb.master_node_id,
        boot_timeout_ms=rb.boot_timeout, enable_timeout_ms=rb.enable_timeout,
        tpdo_timeout_ms=rb.pdo_timeout, env_timeout_ms=rb.environment_timeout,
        fault_reset="RB_FAULT_RESET_MANUAL" if rb.fault_reset == "manual" else "RB_FAULT_RESET_NEVER",
        rpdo=pdo(rb.rpdo), tpdo=pdo(rb.tpdo),
        rpdo_cw_off=rb.rpdo.offset(0x6040), rpdo_vel_off=rb.rpdo.offset(0x60FF),
        tpdo_sw_off=rb.tpdo.offset(0x6041), tpdo_vel_off=0xFF if vel_off is None else vel_off,
        sdo=[dict(index=s.index, subindex=s.subindex, size=s.size, value=s.value,
                  add_node_id=int(s.add_node_id), name=s.name) for s in sdos],
        units_per_mm_s=rb.units_per_mm_s, velocity_unit=rb.velocity_unit, bitrate=rb.bitrate,
        envelope=lower_envelope(rb),
    )


def render_robot(robot: Robot, render) -> dict[str, str]:
    ctx = dict(r=lower(robot), robot_format=ROBOT_FORMAT_VERSION, robot_file=Path(robot.file).name)
    return {
        "robutt_robot.h": render("robot.h.j2", filename="robutt_robot.h", guard="ROBUTT_ROBOT_H", **ctx),
        "robutt_robot.c": render("robot.c.j2", filename="robutt_robot.c", guard="", **ctx),
    }
