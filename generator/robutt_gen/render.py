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


def environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        autoescape=False,
    )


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
        ("N_MF_POINTS", len(t.points)), ("N_MF_USES", max(1, len(t.mf_uses))),
        ("N_CELLS", len(t.cells)), ("N_CODE", len(t.code)), ("N_RULES", len(t.rules)),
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
        tnorm={"min": 0, "product": 1, "lukasiewicz": 2}[kb.tnorm],
        tconorm={"max": 0, "probsum": 1, "bounded": 2}[kb.tconorm],
        desirability={"scale": 0, "clip": 1}[kb.desirability],
        arbitration={"cooperative": 0, "competitive": 1}[kb.arbitration],
        min_activation=q15(kb.min_activation),
        rules_file=[d for d, _ in kb.files if d.endswith(".xml")][-1].rsplit("/", 1)[-1],
    )
    return {
        "robutt_kb.h": render("kb.h.j2", filename="robutt_kb.h", guard="ROBUTT_KB_H", **ctx),
        "robutt_kb.c": render("kb.c.j2", filename="robutt_kb.c", guard="", **ctx),
    }
