"""Floating-point reference evaluator: the oracle for the fixed-point runtime.

It implements the semantics of docs/knowledge-format.md directly on the
model (not on the generated tables), in double precision, with exact
centroids: every clipped piecewise-linear set is integrated in closed form.
The only thing it shares with the runtime is the input representation:
crisp inputs are taken at Q4 (1/16 unit) resolution, as the snapshot
carries them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .fixed import q4
from .model import KnowledgeBase, Op, Pred, operands

NEAR = 1.0 / 4096  # a decision closer than this to its threshold is "near"


def tnorm(kind, xs):
    if kind == "min":
        return min(xs)
    if kind == "product":
        return math.prod(xs)
    v = xs[0]
    for x in xs[1:]:
        v = max(v + x - 1.0, 0.0)
    return v


def tconorm(kind, xs):
    if kind == "max":
        return max(xs)
    v = xs[0]
    for x in xs[1:]:
        v = v + x - v * x if kind == "probsum" else min(v + x, 1.0)
    return v


@dataclass
class Obj:
    cls: str
    distance: float
    heading: float
    radius: float
    name: str = ""


@dataclass
class Result:
    values: dict            # output name -> crisp value (units)
    fired: dict             # output name -> True if rules fired
    activation: dict        # behaviour -> trigger degree
    active: dict            # behaviour -> its rules ran
    above: dict             # behaviour -> trigger at or above threshold (hysteresis state)
    rules_evaluated: int
    near_decision: bool = False   # a threshold/ref choice within NEAR: fixed point may differ
    rule_strength: list = field(default_factory=list)
    rule_alpha: list = field(default_factory=list)  # strength after the behaviour's desirability


def quantise(o: Obj):
    """The runtime's view of an object: Q4 integers, back in units."""
    d, h, r = q4(o.distance), q4(o.heading), q4(o.radius)
    h %= 360 * 16
    return d / 16.0, h / 16.0, r / 16.0


def _source(var, d, h, r):
    if var.source == "clearance":
        x = max(d - r, 0.0)
    elif var.source == "distance":
        x = d
    elif var.source == "heading":
        return h
    else:
        x = r
    return min(max(x, var.lo), var.hi)


class Evaluator:
    def __init__(self, kb: KnowledgeBase):
        self.kb = kb
        self.var = {v.name: v for v in kb.inputs}
        self._cells = {}

    def degrees(self, objs):
        """Per object: {(var, set): degree}."""
        out = []
        for o in objs:
            d, h, r = quantise(o)
            deg = {}
            for v in self.kb.inputs:
                x = _source(v, d, h, r)
                for s in v.sets:
                    deg[(v.name, s.name)] = s.mu(x)
            out.append((o.cls, deg))
        return out

    def cell(self, cls, preds, degs):
        # the same cell is read by many rules: compute it once per evaluation
        key = (cls, tuple(sorted((p.var, p.set) for p in preds)))
        memo = self._cells
        if key not in memo:
            vals = [tnorm(self.kb.tnorm, [dg[(p.var, p.set)] for p in preds])
                    for c, dg in degs if c == cls]
            memo[key] = tconorm(self.kb.tconorm, vals) if vals else 0.0
        return memo[key]

    def ante(self, node, degs, tn, tc):
        if node is None:
            return 1.0
        if isinstance(node, Pred):
            return self.cell(node.cls, [node], degs)
        if node.kind == "not":
            return 1.0 - self.ante(node.children[0], degs, tn, tc)
        items = [self.cell(op[1], op[2], degs) if op[0] == "cell" else self.ante(op[1], degs, tn, tc)
                 for op in operands(node)]
        if len(items) == 1:
            return items[0]
        return tnorm(tn, items) if node.kind == "and" else tconorm(tc, items)

    def evaluate(self, objs, prev_active=None) -> Result:
        kb = self.kb
        self._cells = {}
        degs = self.degrees(objs)
        near = False
        act, active, des = {}, {}, {}
        for b in kb.behaviours:
            mu = self.ante(b.trigger, degs, b.tnorm, b.tconorm)
            act[b.name] = mu
            was = bool(prev_active and prev_active.get(b.name))
            th = b.threshold - b.hysteresis if was else b.threshold
            active[b.name] = mu >= th
            if abs(mu - th) < NEAR and b.threshold > 0:
                near = True
            des[b.name] = b.weight * mu
        runs = [b for b in kb.behaviours if active[b.name]]
        if kb.arbitration == "competitive" and runs:
            best = max(des[b.name] for b in runs)
            winners = [b for b in runs if des[b.name] == best]
            if sum(1 for b in runs if best - des[b.name] < NEAR) > 1:
                near = True
            runs = winners[:1]
        # per output set: aggregated activation
        alpha = {}
        evaluated = 0
        strengths, alphas = [], []
        for b in kb.behaviours:
            per = {}
            for r in b.rules:
                if b not in runs:
                    strengths.append(0.0)
                    alphas.append(0.0)
                    continue
                w = self.ante(r.ante, degs, b.tnorm, b.tconorm)
                evaluated += 1 if active[b.name] else 0
                strengths.append(w)
                w = w * des[b.name] if kb.desirability == "scale" else min(w, des[b.name])
                alphas.append(w)
                for (o, s, _l) in r.cons:
                    per.setdefault((o, s), []).append(w)
            for key, ws in per.items():
                alpha.setdefault(key, []).append(tconorm(b.tconorm, ws))
            if b not in runs and active[b.name]:
                evaluated += 0
        # rules of active-but-losing behaviours (competitive) were not evaluated
        alpha = {k: tconorm(kb.tconorm, v) for k, v in alpha.items()}
        values, fired = {}, {}
        for v in kb.outputs:
            hs = [(s, alpha.get((v.name, s.name), 0.0)) for s in v.sets]
            top = max((h for _, h in hs), default=0.0)
            if abs(top - kb.min_activation) < NEAR:
                near = True
            # no set above 0 gives nothing to defuzzify even when
            # min_activation is 0: the C engine (rb_defuzz.c) defaults then
            if top < kb.min_activation or top <= 0.0:
                values[v.name], fired[v.name] = v.default, False
                continue
            val, amb = defuzzify(v, hs)
            near = near or amb
            if val is None:  # directions that cancel: no mean direction, unsure
                values[v.name], fired[v.name] = v.default, False
                continue
            values[v.name], fired[v.name] = val, True
        # unsure of the direction: then the speed is the safe default too
        speed = next((v for v in kb.outputs if v.role == "speed"), None)
        direction = next((v for v in kb.outputs if v.role == "direction"), None)
        if speed is not None and direction is not None and not fired[direction.name]:
            values[speed.name], fired[speed.name] = speed.default, False
        ran = {b.name: b in runs for b in kb.behaviours}
        return Result(values=values, fired=fired, activation=act, active=ran, above=active,
                      rules_evaluated=evaluated, near_decision=near, rule_strength=strengths,
                      rule_alpha=alphas)

    def cell_keys(self):
        """Every map cell the base reads (triggers and rules), as (class,
        ((var, set), ...)) with the terms in variable order, in the order of
        the compiled tables' cells (class, then the sets' table indices)."""
        kb = self.kb
        order = {}  # set name -> (variable index, set index): the tables' set order
        for vi, v in enumerate(kb.inputs):
            for si, s in enumerate(v.sets):
                order[s.name] = (vi, si)
        keys = set()

        def collect(node):
            if node is None:
                return
            if isinstance(node, Pred):
                keys.add((node.cls, ((node.var, node.set),)))
                return
            if node.kind == "not":
                collect(node.children[0])
                return
            for op in operands(node):
                if op[0] == "cell":
                    keys.add((op[1], tuple(sorted(((p.var, p.set) for p in op[2]), key=lambda t: order[t[1]]))))
                else:
                    collect(op[1])

        for b in kb.behaviours:
            collect(b.trigger)
            for r in b.rules:
                collect(r.ante)
        cls_index = {c: i for i, c in enumerate(kb.classes)}
        return sorted(keys, key=lambda k: (cls_index[k[0]], tuple(order[s] for _, s in k[1])))

    def explain_cells(self, objs):
        """The map cells above 0 for these objects, each with the object that
        gave its degree (the largest of the objects' own degrees, the first
        on a tie): [(class, [set, ...], degree, object index from 0)]."""
        degs = self.degrees(objs)
        out = []
        for cls, terms in self.cell_keys():
            own = [(k, tnorm(self.kb.tnorm, [dg[t] for t in terms])) for k, (c, dg) in enumerate(degs) if c == cls]
            if not own:
                continue
            value = tconorm(self.kb.tconorm, [v for _, v in own])
            if value <= 0.0:
                continue
            best = max(own, key=lambda kv: kv[1])  # max keeps the first of equal ones
            out.append((cls, [s for _, s in terms], value, best[0]))
        return out


def set_points(v, s):
    """The set as a trapezoid in the output's coordinates (untrapeze on a
    circular output becomes the wrapped trapezoid it equals)."""
    a, b, c, d = s.pts
    if s.kind == "untrapeze":
        P = v.hi - v.lo
        a, b, c, d = c - P, d - P, a, b
    return a, b, c, d


def clipped(a, b, c, d, h):
    """Area and first moment of min(h, trapezoid(a, b, c, d)), exactly."""
    r, f, L = b - a, d - c, d - a
    area = h * L - h * h * (r + f) / 2.0
    mom_local = h * L * L / 2.0 - h * h * L * f / 2.0 + h ** 3 * (f * f - r * r) / 6.0
    return area, mom_local + a * area


def centre(a, b, c, d):
    if d == a:
        return a
    ar, m = clipped(a, b, c, d, 1.0)
    return m / ar


def defuzzify(v, hs):
    """Returns (value, ambiguous); value None when a circular output's parts
    cancel (no mean direction: unsure)."""
    items = [(set_points(v, s), h) for s, h in hs if h > 0.0]
    P = v.hi - v.lo
    if v.defuzz == "centroid":
        parts = [(clipped(*p, h), p) for p, h in items]
        weight = [(ar, m / ar if ar > 0 else centre(*p)) for ((ar, m), p) in parts]
    else:
        weight = [(h, centre(*p)) for p, h in items]
    if not v.circular:
        tot = sum(w for w, _ in weight)
        return sum(w * x for w, x in weight) / tot, False
    # circular: unwrap every part into the half turn around the set whose
    # centre is closest to the weighted mean direction, take the linear
    # mean, wrap it into [lo, hi).
    sets = [set_points(v, s) for s in v.sets]
    cen = [centre(*p) for p in sets]
    ang = [math.radians((c - v.lo) * 360.0 / P) for c in cen]
    vc = sum(w * math.cos(math.radians((x - v.lo) * 360.0 / P)) for w, x in weight)
    vs = sum(w * math.sin(math.radians((x - v.lo) * 360.0 / P)) for w, x in weight)
    total = sum(w for w, _ in weight)
    scale = math.hypot(vc, vs)
    if scale <= 1e-9 * total:
        # the parts cancel (E and W at equal weight): no mean direction, so
        # no window; the runtime calls it unsure (rb_defuzz.c NO_WINDOW), and
        # so does this, a decision edge as any
        return None, True
    dots = [vc * math.cos(a) + vs * math.sin(a) for a in ang]
    best = max(dots)
    ref = cen[dots.index(best)]
    cand = [cen[i] for i, d in enumerate(dots) if best - d < 1e-3 * scale]

    def mean(r):
        tot = acc = 0.0
        for w, x in weight:
            if abs(abs((x - r) % P) - P / 2) < 1e-9:
                x = r  # exactly opposite: half a turn either way, so at the centre
            while x - r > P / 2:
                x -= P
            while x - r < -P / 2:
                x += P
            tot += w
            acc += w * x
        return (acc / tot - v.lo) % P + v.lo

    val = mean(ref)
    # another window within rounding of the best only matters if it moves
    # the result by more than a hundredth of a unit
    # and contributions that cancel within the rounding of their weights
    # (opposite sets near their tops, where a clipped area is flat in the
    # height) leave no direction the runtime can see: it may take another
    # window (found by hypothesis: E at 1.0 against W at 0.997)
    amb = (scale < 1e-9 or scale < 1e-4 * total
           or any(abs(((mean(r) - val + P / 2) % P) - P / 2) > 0.01 for r in cand))
    # a part within one Q4 step of the unwrap edge (but not on it: exact
    # half turns unwrap alike in both) may fall on the other side in Q4
    for w, x in weight:
        dd = (x - ref) % P
        if 1e-9 < abs(dd - P / 2) < 1.0 / 16:
            amb = True
    return val, amb
