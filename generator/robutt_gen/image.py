"""Stage 5c: the compiled knowledge as one binary image (a .rbk file).

Pure: (tables, robot, fingerprint) -> bytes, deterministic byte for byte.
The layout is docs/knowledge-image.md; the C reader is
firmware/src/rb_kb_image.c, whose _Static_asserts pin every record below.
Each section is an array of the very C records of rb_kb_format.h and
rb_robot.h, little-endian, so the firmware binds them in place.

One more table is one line in SECTIONS here and one line in
RB_KB_IMAGE_ARRAYS (firmware/include/rb_kb_image.h).
"""
from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from typing import Callable

from . import FORMAT_VERSION
from .fixed import q15
from .robot import ROBOT_FORMAT_VERSION

MAGIC = b"RBKI"
IMAGE_VERSION = 1
# rb_rset_t's base is an int16_t: every entry it can name (the tables and
# the region sets' constants) lies at or below MAX_POINTS, and a table's
# base (its offset less the steps from the domain's min to its start) at
# or above MIN_BASE
MAX_POINTS = 0x7FFF
MIN_BASE = -0x8000
HEADER = struct.Struct("<4sHHIIIIIHH32s32s")  # rb_kb_image_header_t, 96 bytes
SECTION = struct.Struct("<HHIII")             # rb_kb_image_section_t, 16 bytes
ALIGN = 8
CRC_FROM = 16
NAME_LEN = 32


@dataclass(frozen=True)
class Section:
    id: int
    name: str
    fmt: str                     # struct format of one record (C layout, padding as 'x')
    rows: Callable               # (tables, ctx) -> list of records (tuples, or ints for one field)


def _pad(rows, empty):
    """A C array needs an entry: the generator gives the empty tables a
    harmless one (render.py), and the image holds the same arrays."""
    return rows if rows else [empty]


def _invar(v):
    return (v["source"], v["circular"], v["shift"], v["n_knots"], v["min"], v["max"], v["first_knot"],
            v["first_mask"], v["first_bucket"], v["last_bucket"], v["bucket_shift"], v["bucket_knots"],
            v["first_mf"], v["n_mfs"])


def _mf(t, m):
    return (m["lo"], m["n"], m["below"], m["above"], m["var"], t.invars[m["var"]]["shift"], m["offset"], 0)


def _class(c):
    return (c["uses"], c["gate_lo"], c["gate_hi"], c["first_cell"], c["n_cells"], c["first_grid"],
            c["first_rset_a"], c["first_rset_b"], c["k_a"], c["k_b"], c["map"], c["var_a"], c["var_b"],
            c["fast"], c["kinds"], 0, c["step_lo_a"], c["step_lo_b"], c["first_step_a"], c["n_steps_a"],
            c["first_step_b"], c["n_steps_b"])


def _cell(c):
    return (c["cls"], len(c["mf"]), *(list(c["mf"]) + [0, 0, 0, 0])[:4], c["run_end"])


def _rule(r):
    return (r["ante"]["code"], r["ante"]["len"], r["first_cons"], r["n_cons"], r["guard"], r["flat"], r["beh"])


def _behaviour(b):
    return (b["trigger"]["code"], b["trigger"]["len"], b["threshold"], b["hysteresis"], b["weight"],
            b["tnorm"], b["tconorm"], b["first_rule"], b["n_rules"])


def _outvar(o):
    return (o["min"], o["max"], o["default"], o["first_set"], o["n_sets"], o["circular"], o["defuzz"])


def _outset(s):
    return (s["a"], s["b"], s["c"], s["d"], s["centre"], s["cos"], s["sin"], s["c3"], s["len"], s["rf"],
            s["f"], s["sym"])


# rb_robot_t (rb_robot.h), 700 bytes: the fixed part, then the PDOs, the
# PDO offsets, the SDO list (RB_ROBOT_MAX_SDO entries) and the envelope.
ROBOT_MAX_SDO = 40
ROBOT_MAX_PDO_MAP = 4
ROBOT_FMT = ("<II" + "Bbhiii" * 3 + "i" * 9 + "iiiiii" + "HHHHHHBBHHHHBB"
             + ("HBBB3x" + "HBB" * ROBOT_MAX_PDO_MAP) * 2 + "BBBBHH" + "HBBIB3x" * ROBOT_MAX_SDO
             + "B3xIiiii")


def _robot_record(r: dict, fingerprint32: int) -> tuple:
    vals = [ROBOT_FORMAT_VERSION, fingerprint32]  # checked again by bind
    for w in r["wheels"]:
        vals += [w["node_id"], w["polarity"], w["angle"], *w["inv"]]
    for row in r["fwd"]:
        vals += list(row)
    vals += [r["max_wheel_vel"], r["max_speed"], r["max_jog"], r["lin_accel"], r["lin_decel"], r["ang_accel"]]
    vals += [r["control_period_ms"], r["master_hb_ms"], r["drive_hb_ms"], r["drive_hb_timeout_ms"],
             r["master_hb_timeout_ms"], r["sdo_timeout_ms"], r["sdo_retries"], r["master_node_id"],
             r["boot_timeout_ms"], r["enable_timeout_ms"], r["tpdo_timeout_ms"], r["env_timeout_ms"],
             1 if r["fault_reset"] == "RB_FAULT_RESET_MANUAL" else 0, 0]
    for key in ("rpdo", "tpdo"):
        p = r[key]
        vals += [p["cob_base"], p["n_map"], p["dlc"], p["trans_type"]]
        maps = p["maps"] + [dict(index=0, subindex=0, bits=0)] * (ROBOT_MAX_PDO_MAP - len(p["maps"]))
        for m in maps:
            vals += [m["index"], m["subindex"], m["bits"]]
    vals += [r["rpdo_cw_off"], r["rpdo_vel_off"], r["tpdo_sw_off"], r["tpdo_vel_off"], len(r["sdo"]), 0]
    sdos = r["sdo"] + [dict(index=0, subindex=0, size=0, value=0, add_node_id=0)] * (ROBOT_MAX_SDO - len(r["sdo"]))
    for s in sdos:
        vals += [s["index"], s["subindex"], s["size"], s["value"], s["add_node_id"]]
    e = r["envelope"]
    vals += [e["enabled"], e["classes"], e["reserve"], e["brake"], e["brake2"], e["vmax"]]
    return tuple(vals)


def _names(t, ctx) -> bytes:
    kb = ctx["kb"]
    strings = [ctx["robot_name"], kb.rules_file]
    strings += [c["name"] for c in t.classes] + [v["name"] for v in t.invars]
    strings += [o["name"] for o in t.outvars] + [v.unit for v in kb.outputs] + [b["name"] for b in t.behaviours]
    strings += [m["name"].split(".", 1)[1] for m in t.mfs]  # "var.set": the set's own name
    return b"".join(s.encode("utf-8") + b"\0" for s in strings)


def _params(t, ctx):
    kb = ctx["kb"]
    roles = {r: 0xFF for r in ("speed", "direction", "rotation")}
    roles.update({o["role"]: i for i, o in enumerate(t.outvars) if o["role"]})
    return [({"min": 0, "product": 1, "lukasiewicz": 2}[kb.tnorm], {"max": 0, "probsum": 1, "bounded": 2}[kb.tconorm],
             {"scale": 0, "clip": 1}[kb.desirability], {"cooperative": 0, "competitive": 1}[kb.arbitration],
             q15(kb.min_activation), roles["speed"], roles["direction"], roles["rotation"], 0, kb.max_objects)]


SECTIONS = (
    Section(1, "params", "<BBBBHBBBBH", _params),
    Section(2, "robot", ROBOT_FMT, lambda t, c: [] if c["robot"] is None else [_robot_record(c["robot"], c["fp32"])]),
    Section(3, "names", "<B", lambda t, c: list(_names(t, c))),
    Section(4, "rule_lines", "<I", lambda t, c: [r["line"] for r in t.rules]),
    Section(16, "invars", "<BBBBiiHHHHBBBB", lambda t, c: [_invar(v) for v in t.invars]),
    Section(17, "knots", "<i", lambda t, c: list(t.knots)),
    Section(18, "masks", "<Q", lambda t, c: list(t.masks)),
    Section(19, "buckets", "<B", lambda t, c: list(t.buckets)),
    Section(20, "rsets", "<hBB", lambda t, c: _pad([(r["base"], r["mul"], r["slot"]) for r in t.rsets], (0, 0, 0))),
    Section(21, "mfs", "<iHHHBBHH", lambda t, c: [_mf(t, m) for m in t.mfs]),
    Section(22, "mf_points", "<H", lambda t, c: list(t.points)),
    Section(23, "classes", "<QiiHHHHHBBBBBBBB2xiiHHHH4x", lambda t, c: [_class(x) for x in t.classes]),
    Section(24, "cells", "<BB4HH", lambda t, c: [_cell(x) for x in t.cells]),
    Section(25, "grid", "<H", lambda t, c: _pad(list(t.grid), 0)),
    Section(26, "code", "<H", lambda t, c: list(t.code)),
    Section(27, "rules", "<HHHHHBB", lambda t, c: [_rule(r) for r in t.rules]),
    Section(28, "guard_first", "<H", lambda t, c: list(t.guard_first)),
    Section(29, "guarded", "<HHHBB", lambda t, c: _pad([(g["rule"], g["other"], g["first_cons"], g["n_cons"], g["beh"])
                                                         for g in t.guarded], (0, 0, 0, 0, 0))),
    Section(30, "unguarded", "<I", lambda t, c: list(t.unguarded)),
    Section(31, "cons", "<H", lambda t, c: list(t.cons)),
    Section(32, "behaviours", "<HHHHHBBHH", lambda t, c: [_behaviour(b) for b in t.behaviours]),
    Section(33, "outvars", "<iiiHBBB3x", lambda t, c: [_outvar(o) for o in t.outvars]),
    Section(34, "outsets", "<iiiiihhqiiiB3x", lambda t, c: [_outset(s) for s in t.outsets]),
    Section(35, "steps", "<IIIII", lambda t, c: [(*s["k"], *s["d"], s["at"]) for s in t.steps]),
)

RECORD_SIZES = {s.name: struct.calcsize(s.fmt) for s in SECTIONS}


def _align(n: int) -> int:
    return (n + ALIGN - 1) // ALIGN * ALIGN


def pack(tables, kb, robot_lowered, fingerprint: str, diags) -> bytes:
    """The image of compiled tables. robot_lowered: robot.lower(robot) or
    None. A value that does not fit its C field is an error in diags (all
    of them), then KbError. kb.xsd keeps names and counts in range, so
    these are a last guard, not something a valid base meets."""
    where = (kb.loc.file, kb.loc.line)
    name = kb.name.encode("utf-8")
    if not name or len(name) > NAME_LEN:
        diags.error(where[0], where[1], f"the knowledge base name '{kb.name}' takes {len(name)} bytes; an image holds 1 to {NAME_LEN}")
    if len(tables.points) > MAX_POINTS:
        # a region set's base is 16 bits (table format 4): a base this big
        # is the user's, not a generator bug, so say what to change (and
        # stop before the sections, whose packing would fail on it too)
        diags.error(where[0], where[1], f"the input sets' lookup tables take {len(tables.points)} entries; "
                    f"table format {FORMAT_VERSION} reads at most {MAX_POINTS}: lower limits@resolution, "
                    "or use fewer distinct set shapes")
        diags.raise_if_errors()
    # a region set's table read is mf_points[base + g], g counted in table
    # steps from the domain's min: a set whose table starts more than 2^15
    # steps into a wide domain on a fine grid needs a base below int16
    deepest = {}
    for r in tables.rsets:
        if r["base"] < MIN_BASE:
            v = tables.mfs[r["mf"]]["var"]
            deepest[v] = min(deepest.get(v, 0), r["base"])
    for v, base in sorted(deepest.items()):
        var = kb.inputs[v]
        diags.error(var.loc.file, var.loc.line, f"input variable '{var.name}': a set's table starts {-base} steps into "
                    f"the domain; table format {FORMAT_VERSION} reads at most {-MIN_BASE}: narrow the domain, or put the "
                    "sets' corners on a coarser grid")
    diags.raise_if_errors()
    fp32 = int(fingerprint[:8], 16)
    ctx = dict(kb=kb, robot=robot_lowered, fp32=fp32,
               robot_name="" if robot_lowered is None else robot_lowered["name"])
    bodies = []
    for s in SECTIONS:
        rec = struct.Struct(s.fmt)
        rows = s.rows(tables, ctx)
        if len(rows) > 0xFFFF:
            diags.error(where[0], where[1], f"image section {s.name}: {len(rows)} records; an image holds at most 65535")
        try:
            body = b"".join(rec.pack(*(r if isinstance(r, tuple) else (r,))) for r in rows)
        except struct.error as exc:
            diags.error(where[0], where[1], f"image section {s.name}: a value does not fit its field ({exc})")
            body = b""
        bodies.append((s, len(rows), body))
    diags.raise_if_errors()
    at = _align(HEADER.size + SECTION.size * len(SECTIONS))
    table, data = [], bytearray()
    for s, count, body in bodies:
        table.append(SECTION.pack(s.id, RECORD_SIZES[s.name], at, count, 0))
        data += b"\0" * (at - HEADER.size - SECTION.size * len(SECTIONS) - len(data))
        data += body
        at = _align(at + len(body))
    data += b"\0" * (at - HEADER.size - SECTION.size * len(SECTIONS) - len(data))
    length = HEADER.size + SECTION.size * len(SECTIONS) + len(data)
    head = HEADER.pack(MAGIC, IMAGE_VERSION, HEADER.size, length, 0, FORMAT_VERSION, ROBOT_FORMAT_VERSION, fp32,
                       len(SECTIONS), SECTION.size, bytes.fromhex(fingerprint[:64]), name)
    body = head[CRC_FROM:] + b"".join(table) + bytes(data)
    crc = zlib.crc32(body) & 0xFFFFFFFF
    return head[:12] + struct.pack("<I", crc) + body


def c_array(image: bytes, fingerprint: str) -> dict[str, str]:
    """The image as C source for the firmware's flash (rb_kb_default_image):
    robutt_kb_image.c, 8-aligned so that bind may read it in place."""
    rows = [", ".join(f"0x{b:02x}" for b in image[i:i + 16]) for i in range(0, len(image), 16)]
    text = ("/* Generated by robutt-gen from the knowledge base; do not edit.\n"
            " * The packed knowledge image (docs/knowledge-image.md), fingerprint\n"
            f" * {fingerprint[:16]}: rb_kb_bind() binds it at init. */\n"
            "#include <stdint.h>\n\n"
            f"const uint32_t rb_kb_default_image_len = {len(image)}u;\n"
            f"_Alignas(8) const uint8_t rb_kb_default_image[{len(image)}] = {{\n"
            + "".join(f"    {r},\n" for r in rows) + "};\n")
    return {"robutt_kb_image.c": text}
