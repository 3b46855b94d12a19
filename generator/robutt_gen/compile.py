"""Stage 5a: lower the checked model into fixed-point tables.

Pure functions of the model: the same knowledge base always gives the same
tables. Output is a plain dict that the templates render.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field

from lxml import etree

from . import FORMAT_VERSION
from .fixed import Q15_ONE, interp, q4, q15
from .model import KnowledgeBase, Op, Pred, operands

TNORM = {"min": 0, "product": 1, "lukasiewicz": 2}
TCONORM = {"max": 0, "probsum": 1, "bounded": 2}
SOURCE = {"clearance": 0, "distance": 1, "heading": 2, "radius": 3}
OP_CELL, OP_AND, OP_OR, OP_NOT, OP_CONST = 0, 1, 2, 3, 4
GUARD_NONE = 0xFFFF  # RB_NO_GUARD
MAX_STACK = 16
MAX_SHIFT = 12


def fingerprint(kb: KnowledgeBase, extra_roots=()) -> str:
    """sha256 over the canonical XML (C14N, comments dropped) of every file,
    by file name within the KB folder, in sorted order."""
    h = hashlib.sha256()
    items = [(disp.rsplit("/", 1)[-1], root) for disp, root in kb.files] + list(extra_roots)
    for name, root in sorted(items, key=lambda t: t[0]):
        h.update(name.encode() + b"\0")
        h.update(etree.tostring(root, method="c14n", with_comments=False))
        h.update(b"\0")
    return h.hexdigest()


def _tz(v: int) -> int:
    if v == 0:
        return MAX_SHIFT
    n = 0
    while v % 2 == 0 and n < MAX_SHIFT:
        v //= 2
        n += 1
    return n


@dataclass
class Tables:
    kb_name: str
    fingerprint: str
    invars: list = field(default_factory=list)
    knots: list = field(default_factory=list)
    masks: list = field(default_factory=list)
    mfs: list = field(default_factory=list)
    points: list = field(default_factory=list)
    mf_uses: list = field(default_factory=list)
    classes: list = field(default_factory=list)
    cells: list = field(default_factory=list)
    code: list = field(default_factory=list)
    rules: list = field(default_factory=list)
    cons: list = field(default_factory=list)
    behaviours: list = field(default_factory=list)
    outvars: list = field(default_factory=list)
    outsets: list = field(default_factory=list)
    max_stack: int = 0
    mf_error: dict = field(default_factory=dict)  # mf name -> worst |LUT - exact|
    notes: list = field(default_factory=list)


def _hull(s, var):
    """Where a set's table must reach [Q4]: from its first to its last
    breakpoint, except that a shoulder at the domain's edge (a = b = min or
    c = d = max) is constant out there, so its flat part needs no entries."""
    a, b, c, d = (q4(p) for p in s.pts)
    lo, hi = a, d
    if s.kind in ("trapeze", "untrapeze"):
        if a == b == q4(var.lo):
            lo = c
        if c == d == q4(var.hi):
            hi = b
    if hi <= lo:  # a set constant over the whole domain
        hi = lo + 1
    return lo, hi


def _lut_for_var(var, resolution):
    lo_r = q4(var.lo)
    knots = sorted({q4(p) for s in var.sets for p in _hull(s, var)} | {q4(p) for s in var.sets for p in s.pts})
    shift = min([_tz(k - lo_r) for k in knots] + [MAX_SHIFT])
    while True:
        step = 1 << shift
        spans = []
        for s in var.sets:
            a, d = _hull(s, var)
            h0 = lo_r + ((a - lo_r) // step) * step
            h1 = lo_r + -((-(d - lo_r)) // step) * step
            spans.append((h0, (h1 - h0) // step + 1))
        if max(n for _, n in spans) <= resolution or shift >= MAX_SHIFT:
            return shift, spans
        shift += 1


def _mu_raw(s, x_raw):
    return s.mu(x_raw / 16.0)


def _mask(var, probes):
    """Bits of the sets above 0 at any of the raw probe points."""
    m = 0
    for bit, s in enumerate(var.sets):
        if any(_mu_raw(s, x) > 0.0 for x in probes):
            m |= 1 << bit
    return m


def lower(kb: KnowledgeBase, fp: str) -> Tables:
    t = Tables(kb_name=kb.name, fingerprint=fp)
    # ---- inputs and their lookup tables ----------------------------------
    mf_index = {}
    for vi, var in enumerate(kb.inputs):
        shift, spans = _lut_for_var(var, kb.resolution)
        knots = sorted({q4(p) for s in var.sets for p in s.pts})
        first_mf = len(t.mfs)
        masks = []
        for i, k in enumerate(knots + [None]):
            # between knot i-1 and knot i (or the domain edge), then knot i
            left = knots[i - 1] if i > 0 else q4(var.lo) - 1
            right = k if k is not None else q4(var.hi) + 1
            probe = [(left + right) / 2.0]
            if right - left > 1:
                probe += [left + 1, right - 1]
            masks.append(_mask(var, probe) << first_mf)
            if k is not None:
                masks.append(_mask(var, [k]) << first_mf)
        t.invars.append(dict(name=var.name, source=SOURCE[var.source], circular=int(var.circular),
                             shift=shift, min=q4(var.lo), max=q4(var.hi), n_knots=len(knots),
                             first_knot=len(t.knots), first_mask=len(t.masks)))
        t.knots.extend(knots)
        t.masks.extend(masks)
        step = 1 << shift
        for s, (h0, n) in zip(var.sets, spans):
            if s.kind == "singleton":
                h0, n = q4(s.pts[0]), 1
            pts = [q15(_mu_raw(s, h0 + i * step)) for i in range(n)]
            mf_index[s.name] = len(t.mfs)
            t.mfs.append(dict(name=f"{var.name}.{s.name}", lo=h0, n=n, below=pts[0] if s.kind != "singleton" else 0,
                              above=pts[-1] if s.kind != "singleton" else 0, var=vi, offset=len(t.points)))
            t.points.extend(pts)
            # worst error of the interpolated table against the exact set,
            # checked at every raw point next to each knot and grid point
            worst = 0.0
            if s.kind != "singleton":
                probe = set()
                for k in {q4(p) for p in s.pts}:
                    probe.update(range(k - step, k + step + 1))
                for i in range(n):
                    probe.add(h0 + i * step)
                lo_dom, hi_dom = q4(var.lo), q4(var.hi)
                for x in probe:
                    if x < h0 or x > h0 + (n - 1) * step or x < lo_dom or x > hi_dom:
                        continue
                    off = x - h0
                    i, f = off >> shift, off & (step - 1)
                    v = pts[i] if i >= n - 1 else interp(pts[i], pts[i + 1], f, shift)
                    worst = max(worst, abs(v / Q15_ONE - _mu_raw(s, x)))
            t.mf_error[f"{var.name}.{s.name}"] = worst
    # ---- antecedent lowering: collect cells first -------------------------
    cls_index = {c: i for i, c in enumerate(kb.classes)}
    var_index = {v.name: i for i, v in enumerate(kb.inputs)}

    def cell_key(cls, preds):
        terms = sorted((var_index[p.var], mf_index[p.set]) for p in preds)
        return (cls_index[cls], tuple(m for _, m in terms))

    cellset = set()

    def collect(node):
        if isinstance(node, Pred):
            cellset.add(cell_key(node.cls, [node]))
            return
        for op in operands(node):
            if op[0] == "cell":
                cellset.add(cell_key(op[1], op[2]))
            else:
                collect(op[1])

    for b in kb.behaviours:
        if b.trigger is not None:
            collect(b.trigger)
        for r in b.rules:
            collect(r.ante)
    cells = sorted(cellset)
    cell_id = {k: i for i, k in enumerate(cells)}
    for k, (ci, mfs) in enumerate(cells):
        end = k + 1
        while end < len(cells) and cells[end][0] == ci and cells[end][1][0] == mfs[0]:
            end += 1
        t.cells.append(dict(cls=ci, mf=list(mfs), run_end=end,
                            name=kb.classes[ci] + ":" + "&".join(t.mfs[m]["name"].split(".", 1)[1] for m in mfs)))
    for ci, cname in enumerate(kb.classes):
        mine = [i for i, (c, _) in enumerate(cells) if c == ci]
        uses = sorted({m for i in mine for m in cells[i][1]})
        t.classes.append(dict(name=cname, uses=sum(1 << m for m in uses), first_mf_use=len(t.mf_uses), n_mf_uses=len(uses),
                              first_cell=mine[0] if mine else 0, n_cells=len(mine)))
        t.mf_uses.extend(uses)

    # ---- emit postfix programs -------------------------------------------
    def emit(node, out):
        """Returns the stack depth the node needs."""
        if isinstance(node, Pred):
            out.append((OP_CELL << 12) | cell_id[cell_key(node.cls, [node])])
            return 1
        if node.kind == "not":
            depth = emit(node.children[0], out)
            out.append(OP_NOT << 12)
            return depth
        items, depth = 0, 0
        for op in operands(node):
            if op[0] == "cell":
                out.append((OP_CELL << 12) | cell_id[cell_key(op[1], op[2])])
                need = 1
            else:
                need = emit(op[1], out)
            depth = max(depth, items + need)
            items += 1
        if items >= 2:
            out.append(((OP_AND if node.kind == "and" else OP_OR) << 12) | items)
        return depth

    def program(node):
        out = []
        if node is None:
            out.append((OP_CONST << 12) | 1)
            depth = 1
        else:
            depth = emit(node, out)
        t.max_stack = max(t.max_stack, depth)
        first = len(t.code)
        t.code.extend(out)
        return dict(code=first, len=len(out))

    def guard(node):
        """A cell bounding the rule from above: the rule's only cell, or a cell
        that is a direct operand of its top-level AND (every T-norm is at most
        the minimum of its operands). Operands under a NOT or an OR never
        qualify: NOT 0 is 1."""
        if isinstance(node, Pred):
            return cell_id[cell_key(node.cls, [node])]
        if node.kind == "and":
            for op in operands(node):
                if op[0] == "cell":
                    return cell_id[cell_key(op[1], op[2])]
        return GUARD_NONE

    outset_index = {}
    for oi, var in enumerate(kb.outputs):
        first = len(t.outsets)
        P = q4(var.hi) - q4(var.lo)
        for s in var.sets:
            a, b, c, d = (q4(p) for p in s.pts)
            if s.kind == "untrapeze":  # circular only: 1 - trapeze == the wrapped trapezoid
                a, b, c, d = c - P, d - P, a, b
            outset_index[(var.name, s.name)] = len(t.outsets)
            r, f = b - a, d - c
            L = d - a
            if L > 0:
                area = L - (r + f) / 2.0
                mom = (d * d - a * a) / 2.0 - (d * f + a * r) / 2.0 + (f * f - r * r) / 6.0
                centre = mom / area
            else:
                centre = a
            c3 = (f * f - r * r)
            c3q = (abs(c3) + 3) // 6 * (1 if c3 >= 0 else -1)
            cs = sn = 0
            if var.circular:
                ang = math.radians(round(centre) / 16.0 * 360.0 / (var.hi - var.lo))
                cs, sn = (max(-32767, min(32767, int(round(32767 * f(ang))))) for f in (math.cos, math.sin))
            t.outsets.append(dict(name=f"{var.name}.{s.name}", a=a, b=b, c=c, d=d,
                                  centre=int(round(centre)), cos=cs, sin=sn, c3=c3q))
        t.outvars.append(dict(name=var.name, min=q4(var.lo), max=q4(var.hi), default=q4(var.default),
                              first_set=first, n_sets=len(var.sets), circular=int(var.circular),
                              defuzz=0 if var.defuzz == "centroid" else 1, role=var.role))
    for b in kb.behaviours:
        trig = program(b.trigger)
        first_rule = len(t.rules)
        for r in b.rules:
            ante = program(r.ante)
            cons = [outset_index[(o, s)] for (o, s, _l) in r.cons]
            t.rules.append(dict(ante=ante, first_cons=len(t.cons), n_cons=len(cons), line=r.loc.line,
                                guard=guard(r.ante)))
            t.cons.extend(cons)
        t.behaviours.append(dict(name=b.name, trigger=trig, threshold=q15(b.threshold),
                                 hysteresis=q15(b.hysteresis), weight=q15(b.weight),
                                 tnorm=TNORM[b.tnorm], tconorm=TCONORM[b.tconorm],
                                 first_rule=first_rule, n_rules=len(b.rules)))
    return t


SIZES = {"invars": 16, "knots": 4, "masks": 8, "mfs": 16, "points": 2, "mf_uses": 2, "classes": 16, "cells": 12,
         "code": 2, "rules": 10, "cons": 2, "behaviours": 16, "outvars": 20, "outsets": 32}


def table_bytes(t: Tables) -> dict:
    return {k: SIZES[k] * len(getattr(t, k)) for k in SIZES}
