"""Stage 5a: lower the checked model into fixed-point tables.

Pure functions of the model: the same knowledge base always gives the same
tables. Output is a plain dict that the templates render.
"""
from __future__ import annotations

import bisect
import hashlib
import math
from dataclasses import dataclass, field

from lxml import etree

from . import FORMAT_VERSION, mapsteps
from .fixed import Q15_ONE, interp, q4, q15
from .model import KnowledgeBase, Op, Pred, operands, stack_depth

TNORM = {"min": 0, "product": 1, "lukasiewicz": 2}
TCONORM = {"max": 0, "probsum": 1, "bounded": 2}
SOURCE = {"clearance": 0, "distance": 1, "heading": 2, "radius": 3}
OP_CELL, OP_AND, OP_OR, OP_NOT, OP_CONST = 0, 1, 2, 3, 4
GUARD_NONE = 0xFFFF  # RB_NO_GUARD
GUARDED_PROGRAM = 0xFFFF  # RB_GUARDED_PROGRAM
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
    buckets: list = field(default_factory=list)
    grid: list = field(default_factory=list)
    region_sets: list = field(default_factory=list)   # per variable: its regions' sets, or None
    rsets: list = field(default_factory=list)         # rb_rset_t
    steps: list = field(default_factory=list)         # rb_map_step_t (mapsteps.py)
    consts: dict = field(default_factory=dict)        # constant degree -> its place in points
    guard_first: list = field(default_factory=list)  # per cell, then one past the end
    guarded: list = field(default_factory=list)      # rb_guarded_t, by guard cell
    unguarded: list = field(default_factory=list)    # 32-bit words: rules without a guard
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


MAP_GENERIC, MAP_GRID = 0, 1
NO_VAR = 0xFF
INT32_MIN, INT32_MAX = -(1 << 31), (1 << 31) - 1
MAX_BUCKETS = 256


def _buckets(knots, lo, hi):
    """Region-finding buckets of a variable (rb_invar_t): as wide as the
    closest two knots allow (so a bucket holds at most one knot), wider only
    to stay within MAX_BUCKETS. Entry i counts the knots below the start of
    bucket i."""
    gaps = [b - a for a, b in zip(knots, knots[1:])]
    bshift = max(0, min(gaps or [hi - lo + 1]).bit_length() - 1)
    while ((hi - lo) >> bshift) + 1 > MAX_BUCKETS:
        bshift += 1
    n = ((hi - lo) >> bshift) + 1
    return bshift, [sum(1 for k in knots if k < lo + (i << bshift)) for i in range(n)]


def _c_degree(t, mf, x):
    """rb_fuzzify.c degree(), bit for bit."""
    m = t.mfs[mf]
    shift = t.invars[m["var"]]["shift"]
    pts = t.points[m["offset"]:m["offset"] + m["n"]]
    if x < m["lo"]:
        return m["below"]
    off = x - m["lo"]
    i, f = off >> shift, off & ((1 << shift) - 1)
    last = m["n"] - 1
    if i >= last:
        return pts[last] if i == last and f == 0 else m["above"]
    return interp(pts[i], pts[i + 1], f, shift)


def _regions(t, v, knots, masks):
    """A variable's region tables (rb_invar_t): knots, masks, buckets, and
    for each region the sets above 0 there with how to read their degree
    without degree()'s tests (rb_rset_t). Every set's table ends become
    knots too, so that in each open region a set is read either from its
    table or as a constant; a finer region keeps the mask of the region it
    was cut from, so the sets taken as above 0 do not change."""
    var = t.invars[v]
    lo_d, step = var["min"], 1 << var["shift"]
    mine = range(var["first_mf"], var["first_mf"] + var["n_mfs"])
    ends = {e for m in mine for e in (t.mfs[m]["lo"], t.mfs[m]["lo"] + (t.mfs[m]["n"] - 1) * step)}
    fine = sorted(set(knots) | ends)
    fast = len(fine) <= 255
    if not fast:
        fine = knots

    def parent(x, point):
        """The mask of the original region holding x (a knot if point)."""
        i = bisect.bisect_left(knots, x)
        if point and i < len(knots) and knots[i] == x:
            return masks[2 * i + 1]
        return masks[2 * i]  # strictly between knots[i-1] and knots[i]

    fine_masks, rsets = [], []
    for i in range(2 * len(fine) + 1):
        left = fine[i // 2 - 1] if i // 2 > 0 else None
        if i % 2:  # the knot itself
            x = fine[i // 2]
            mask = parent(x, True)
        else:
            right = fine[i // 2] if i // 2 < len(fine) else None
            x = (left + 1) if left is not None else (right - 1)
            mask = parent(x, False) if left is None or right is None or right - left > 1 else 0
        fine_masks.append(mask)
        entries = []
        for m in mine:
            if not mask >> m & 1:
                continue
            mf = t.mfs[m]
            table_end = mf["lo"] + (mf["n"] - 1) * step
            if i % 2:
                entries.append(("const", m, _c_degree(t, m, x)))
            elif right is not None and right <= mf["lo"]:
                entries.append(("const", m, mf["below"]))
            elif left is not None and left >= table_end:
                entries.append(("const", m, mf["above"]))
            elif left is not None and right is not None and left >= lo_d and (mf["lo"] - lo_d) % step == 0:
                entries.append(("table", m, mf["offset"] - (mf["lo"] - lo_d) // step))
            else:
                fast = False  # a table read would need x below the domain
        rsets.append(entries)
    bshift, buckets = _buckets(fine, var["min"], var["max"])
    # the most knots the runtime may have to step over from a bucket's
    # start: those inside a bucket, all those from the last bucket on (x
    # beyond max uses it), and those below min (x below min starts at 0)
    starts = [var["min"] + (i << bshift) for i in range(len(buckets))]
    inside = [sum(1 for k in fine if b0 <= k < b0 + (1 << bshift)) for b0 in starts[:-1]]
    inside.append(sum(1 for k in fine if k >= starts[-1]))
    inside.append(sum(1 for k in fine if k < var["min"]) + 1)
    gaps_per_bucket = max(inside)
    var.update(n_knots=len(fine), first_knot=len(t.knots) + 1, first_mask=len(t.masks),
               first_bucket=len(t.buckets), last_bucket=len(buckets) - 1, bucket_shift=bshift,
               bucket_knots=gaps_per_bucket)
    t.knots.extend([INT32_MIN] + fine + [INT32_MAX])  # sentinels: no bounds tests
    t.masks.extend(fine_masks)
    t.buckets.extend(buckets)
    t.region_sets.append(rsets if fast else None)


def _class_regions(t, v, uses):
    """Variable v's region sets (rb_rset_t) that a class reads, k per region
    (the most any region has), the rest padded with a constant 0 in the
    variable's pad slot (a grid row or column of sinks): the runtime's loops
    then run a fixed count, with nothing to mispredict. Returns (first, k)."""
    var = t.invars[v]
    lists = [[e for e in entries if uses >> e[1] & 1] for entries in t.region_sets[v]]
    k = max([len(x) for x in lists] + [1])
    first = len(t.rsets)
    pad = ("const", var["first_mf"], 0)
    for entries in lists:
        for i, (kind, m, val) in enumerate(entries + [pad] * (k - len(entries))):
            slot = m - var["first_mf"] + 1 if i < len(entries) else var["n_mfs"] + 1
            if kind == "table":
                t.rsets.append(dict(base=val, mf=m, mul=1, slot=slot))
            else:
                t.consts.setdefault(val, None)
                t.rsets.append(dict(base=("const", val), mf=m, mul=0, slot=slot))
    return first, k


def _grid(t, cells, uses):
    """(var_a, var_b, gate_lo, gate_hi, table, kinds) when a class's cells
    (which read the sets in the mask `uses`) are all one set of var_a, one
    of var_b, or one of each (rb_class_t); None otherwise. The gate is the
    whole int32 range unless every cell reads var_a."""
    var_of = [m["var"] for m in t.mfs]
    used = sorted({var_of[m] for _, mfs in cells for m in mfs})
    if not cells or len(used) > 2:
        return None
    va = used[0]
    vb = used[1] if len(used) == 2 else NO_VAR
    for _, mfs in cells:
        if len(mfs) > 2 or (len(mfs) == 2 and (var_of[mfs[0]] != va or var_of[mfs[1]] != vb)):
            return None
    na = t.invars[va]["n_mfs"]
    stride = t.invars[vb]["n_mfs"] + 2 if vb != NO_VAR else 1
    # rows: no var_a term, its sets, the pad slot; columns likewise for
    # var_b. No such cell, or a pad slot: the sink (rb_class_t).
    table = [len(t.cells)] * ((na + 2) * stride)
    for c, mfs in cells:
        a = b = -1
        for m in mfs:
            if var_of[m] == va:
                a = m - t.invars[va]["first_mf"]
            else:
                b = m - t.invars[vb]["first_mf"]
        table[(a + 1) * stride + (b + 1)] = c
    gate = all(any(var_of[m] == va for m in mfs) for _, mfs in cells)
    # which kinds of cell the class has: var_b alone (row 0), var_a alone
    # (column 0), both; the runtime skips the kinds it has not
    kinds = (int(any(all(var_of[m] != va for m in mfs) for _, mfs in cells))
             | int(any(len(mfs) == 1 and var_of[mfs[0]] == va for _, mfs in cells)) << 1
             | int(any(len(mfs) == 2 for _, mfs in cells)) << 2)
    lo, hi = _gate_range(t, va, uses) if gate else (INT32_MIN, INT32_MAX)
    return va, vb, lo, hi, table, kinds


def _gate_range(t, v, uses):
    """The values of variable v at which some set in `uses` can be above 0,
    as one closed range [lo, hi] read off its region masks: outside it an
    object of a gated grid class adds nothing and is skipped."""
    var = t.invars[v]
    knots = t.knots[var["first_knot"]:var["first_knot"] + var["n_knots"]]
    masks = t.masks[var["first_mask"]:var["first_mask"] + 2 * len(knots) + 1]
    live = [r for r, m in enumerate(masks) if m & uses]
    if not live:
        return INT32_MAX, INT32_MIN  # an empty range: every object is skipped
    first, last = live[0], live[-1]
    # region 2i lies strictly between knot i-1 and knot i; region 2i+1 is knot i
    lo = INT32_MIN if first == 0 else (knots[first // 2 - 1] + 1 if first % 2 == 0 else knots[first // 2])
    hi = INT32_MAX if last == 2 * len(knots) else (knots[last // 2] - 1 if last % 2 == 0 else knots[last // 2])
    return lo, hi


def lower(kb: KnowledgeBase, fp: str) -> Tables:
    t = Tables(kb_name=kb.name, fingerprint=fp)
    # ---- inputs and their lookup tables ----------------------------------
    mf_index = {}
    shared = {}  # a table's entries -> its offset in points
    var_regions = []  # per variable: (knots, masks) for the region-set pass below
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
        var_regions.append((knots, masks))
        t.invars.append(dict(name=var.name, source=SOURCE[var.source], circular=int(var.circular),
                             shift=shift, min=q4(var.lo), max=q4(var.hi), first_mf=first_mf, n_mfs=len(var.sets)))
        step = 1 << shift
        for s, (h0, n) in zip(var.sets, spans):
            if s.kind == "singleton":
                h0, n = q4(s.pts[0]), 1
            pts = [q15(_mu_raw(s, h0 + i * step)) for i in range(n)]
            mf_index[s.name] = len(t.mfs)
            # a set of the same shape as one before it (a cone around each
            # of twelve directions) reads that set's table: an mf names its
            # table by offset and reads only its own n entries, and a region
            # set by its base, so sharing is invisible to the runtime
            key = tuple(pts)
            if key not in shared:
                shared[key] = len(t.points)
                t.points.extend(pts)
            t.mfs.append(dict(name=f"{var.name}.{s.name}", lo=h0, n=n, below=pts[0] if s.kind != "singleton" else 0,
                              above=pts[-1] if s.kind != "singleton" else 0, var=vi, offset=shared[key]))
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
    for vi, (knots, masks) in enumerate(var_regions):
        _regions(t, vi, knots, masks)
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
        cls = dict(name=cname, uses=sum(1 << m for m in uses), first_cell=mine[0] if mine else 0, n_cells=len(mine),
                   map=MAP_GENERIC, var_a=NO_VAR, var_b=NO_VAR, gate_lo=INT32_MIN, gate_hi=INT32_MAX, first_grid=0,
                   fast=0, first_rset_a=0, k_a=0, first_rset_b=0, k_b=0, kinds=0)
        grid = _grid(t, [(i, cells[i][1]) for i in mine], cls["uses"])
        if grid is not None and len(t.grid) + len(grid[4]) <= 0xFFFF:  # first_grid is 16 bits
            va, vb, lo, hi, table, kinds = grid
            cls.update(map=MAP_GRID, var_a=va, var_b=vb, gate_lo=lo, gate_hi=hi, first_grid=len(t.grid), kinds=kinds)
            t.grid.extend(table)
            if t.region_sets[va] is not None and (vb == NO_VAR or t.region_sets[vb] is not None):
                first_a, k_a = _class_regions(t, va, cls["uses"])
                first_b, k_b = _class_regions(t, vb, cls["uses"]) if vb != NO_VAR else (0, 0)
                cls.update(fast=1, first_rset_a=first_a, k_a=k_a, first_rset_b=first_b, k_b=k_b)
        t.classes.append(cls)

    # ---- emit postfix programs -------------------------------------------
    def emit(node, out):
        if isinstance(node, Pred):
            out.append((OP_CELL << 12) | cell_id[cell_key(node.cls, [node])])
            return
        if node.kind == "not":
            emit(node.children[0], out)
            out.append(OP_NOT << 12)
            return
        items = 0
        for op in operands(node):
            if op[0] == "cell":
                out.append((OP_CELL << 12) | cell_id[cell_key(op[1], op[2])])
            else:
                emit(op[1], out)
            items += 1
        if items >= 2:
            out.append(((OP_AND if node.kind == "and" else OP_OR) << 12) | items)

    def program(node):
        out = []
        if node is None:
            out.append((OP_CONST << 12) | 1)
        else:
            emit(node, out)
        t.max_stack = max(t.max_stack, stack_depth(node))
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

    def flat(node):
        """How many cells the rule is the plain AND of (1 for a lone cell),
        in program order, or 0: the runtime then folds them without the
        interpreter."""
        if isinstance(node, Pred):
            return 1
        if node.kind == "and":
            ops = operands(node)
            if all(op[0] == "cell" for op in ops):
                return len(ops)
        return 0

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
                                  centre=int(round(centre)), cos=cs, sin=sn, c3=c3q,
                                  len=L, rf=r + f, f=f, sym=int(r == f and c3q == 0)))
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
                                guard=guard(r.ante), flat=flat(r.ante), beh=len(t.behaviours)))
            t.cons.extend(cons)
        t.behaviours.append(dict(name=b.name, trigger=trig, threshold=q15(b.threshold),
                                 hysteresis=q15(b.hysteresis), weight=q15(b.weight),
                                 tnorm=TNORM[b.tnorm], tconorm=TCONORM[b.tconorm],
                                 first_rule=first_rule, n_rules=len(b.rules)))
    # ---- constant degrees for the region sets, after every table ---------
    for val in t.consts:
        t.consts[val] = len(t.points)
        t.points.append(val)
    for r in t.rsets:
        if isinstance(r["base"], tuple):
            r["base"] = t.consts[r["base"][1]]
    # ---- the maps' table steps, from the finished region sets --------------
    mapsteps.lower_steps(t)
    # ---- the rules each cell guards, and the rules nothing guards ---------
    by_guard = {}
    for i, r in enumerate(t.rules):
        by_guard.setdefault(r["guard"], []).append(i)
    for c in range(len(t.cells)):
        t.guard_first.append(len(t.guarded))
        for i in by_guard.get(c, []):
            r = t.rules[i]
            # the other operand of a flat rule of one or two cells (the
            # guard is its first): the runtime needs nothing else of it
            other = GUARDED_PROGRAM
            code = t.code[r["ante"]["code"]:r["ante"]["code"] + r["ante"]["len"]]
            if r["flat"] == 1 and code[0] & 0x0FFF == c:
                other = len(t.cells) + 1  # the cell that is always 1
            elif r["flat"] == 2 and code[0] & 0x0FFF == c:
                other = code[1] & 0x0FFF
            if r["n_cons"] > 0xFF:
                other = GUARDED_PROGRAM
            t.guarded.append(dict(rule=i, other=other, first_cons=r["first_cons"], n_cons=min(r["n_cons"], 0xFF),
                                  beh=r["beh"]))
    t.guard_first.append(len(t.guarded))
    words = [0] * ((len(t.rules) + 31) // 32 or 1)
    for i, r in enumerate(t.rules):
        if r["guard"] == GUARD_NONE:
            words[i // 32] |= 1 << (i % 32)
    t.unguarded = words
    return t


SIZES = {"invars": 24, "knots": 4, "masks": 8, "buckets": 1, "rsets": 4, "mfs": 16, "points": 2, "grid": 2, "classes": 56,
         "cells": 12,
         "code": 2, "rules": 12, "cons": 2, "behaviours": 16, "outvars": 20, "outsets": 56,
         "guard_first": 2, "guarded": 8, "unguarded": 4, "steps": 20}


def table_bytes(t: Tables) -> dict:
    return {k: SIZES[k] * len(getattr(t, k)) for k in SIZES}
