"""Stage 5b: pure rendering of the lowered tables through jinja2 templates.

Rendering is a function from (tables, context) to text: no I/O, no clock,
no absolute paths. StrictUndefined turns a template typo into an error.
"""
from __future__ import annotations

from pathlib import Path

import jinja2

from . import FORMAT_VERSION
from .compile import Tables
from .fixed import q15

TEMPLATES = Path(__file__).resolve().parent / "templates"


def c_int32(v: int) -> str:
    """An int32_t literal: INT32_MIN has no literal of its own in C."""
    return "(-2147483647 - 1)" if v == -(1 << 31) else str(v)


def c_string(text: str) -> str:
    """The body of a C string literal that reads back as text's UTF-8
    bytes: backslash and quote escaped, '?' escaped (no trigraph can
    form), everything outside printable ASCII as a three-digit octal escape
    (three digits, so a following digit cannot join it)."""
    out = []
    for byte in text.encode("utf-8"):
        ch = chr(byte)
        if ch in '\\"?':
            out.append("\\" + ch)
        elif 0x20 <= byte < 0x7F:
            out.append(ch)
        else:
            out.append(f"\\{byte:03o}")
    return "".join(out)


def c_comment(text: str) -> str:
    """Text that cannot end the /* */ comment it stands in, nor open a
    nested one (-Wcomment), on a single line."""
    return " ".join(str(text).replace("*/", "* /").replace("/*", "/ *").split())


def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )
    env.filters["c_int32"] = c_int32
    env.filters["c_string"] = c_string
    env.filters["c_comment"] = c_comment
    return env


def _rows(values, per_row):
    vals = [str(v) + "u" for v in values]
    return [vals[i:i + per_row] for i in range(0, len(vals), per_row)] or [["0u"]]


def make_renderer(common: dict):
    env = environment()

    def render(template: str, **ctx) -> str:
        full = dict(common)
        full.update(ctx)
        return env.get_template(template).render(**full)

    return render


def render_kb(t: Tables, kb, render) -> dict[str, str]:
    roles = sorted((o["role"], i) for i, o in enumerate(t.outvars) if o["role"])
    counts = [
        ("N_CLASSES", len(t.classes)), ("N_INVARS", len(t.invars)), ("N_MFS", len(t.mfs)),
        ("N_KNOTS", len(t.knots)), ("N_MASKS", len(t.masks)),
        ("N_BUCKETS", len(t.buckets)), ("N_RSETS", max(1, len(t.rsets))), ("N_MF_POINTS", len(t.points)), ("N_GRID", max(1, len(t.grid))),
        ("N_STEPS", max(1, len(t.steps))),
        ("N_CELLS", len(t.cells)), ("N_CODE", len(t.code)), ("N_RULES", len(t.rules)),
        ("N_RULE_WORDS", len(t.unguarded)), ("MAX_REGION_SETS", max([bin(m).count("1") for m in t.masks] + [1])), ("N_GUARDED", max(1, len(t.guarded))),
        ("N_CONS", len(t.cons)), ("N_BEHAVIOURS", len(t.behaviours)),
        ("N_OUTPUTS", len(t.outvars)), ("N_OUTSETS", len(t.outsets)),
        # at least 2: a one-deep stack makes gcc warn about the AND/OR code
        # that such a base never runs
        ("MAX_OBJECTS", kb.max_objects), ("MAX_STACK", max(2, t.max_stack)),
    ]
    role_index = {r: 0xFF for r in ("speed", "direction", "rotation")}
    role_index.update({r: i for r, i in roles})
    ctx = dict(
        t=t, counts=counts, roles=roles, role_index=role_index, units=[v.unit for v in kb.outputs],
        points=_rows(t.points, 12), masks=[[f"UINT64_C(0x{m:016x})" for m in t.masks[i:i + 6]] for i in range(0, len(t.masks), 6)], code=_rows(t.code, 12), cons=_rows(t.cons, 16),
        buckets=_rows(t.buckets, 24), knots=[c_int32(k) for k in t.knots],
        # a C array needs an entry: the empty tables get a harmless one
        rsets=t.rsets or [dict(base=0, mf=0, mul=0, slot=0)], grid=_rows(t.grid or [0], 16),
        steps=t.steps or [dict(k=[0, 0], d=[0, 0], at=0)],
        guard_first=_rows(t.guard_first, 16), guarded=t.guarded or [dict(rule=0, other=0, first_cons=0, n_cons=0, beh=0)],
        unguarded=[f"0x{w:08x}u" for w in t.unguarded],
        tnorm={"min": 0, "product": 1, "lukasiewicz": 2}[kb.tnorm],
        tconorm={"max": 0, "probsum": 1, "bounded": 2}[kb.tconorm],
        desirability={"scale": 0, "clip": 1}[kb.desirability],
        arbitration={"cooperative": 0, "competitive": 1}[kb.arbitration],
        min_activation=q15(kb.min_activation),
        rules_file=kb.rules_file,
    )
    return {
        "robutt_kb.h": render("kb.h.j2", filename="robutt_kb.h", guard="ROBUTT_KB_H", **ctx),
        "robutt_kb.c": render("kb.c.j2", filename="robutt_kb.c", guard="", **ctx),
    }
