"""The object maps' table steps (rb_map_step_t in rb_kb_format.h).

A grid class whose variables have two region sets per region reads each
object's degrees from the steps: inside one table step of a variable no
knot lies, so its two region sets and their table entries are fixed, and
each degree is one multiply-add of a lane (k + d * f) >> 16 that gives,
bit for bit, what the runtime's interpolation of the set's table gives.
They cost 20 bytes of flash each, so a class gets them only while the
MAP_STEPS budget has room for both of its variables (classes in order):
MARMOT's obstacle class takes 860 (500 two-millimetre steps of clearance
up to the end of its last set, 360 one-degree steps of heading), its
target class would take 2,360 and keeps the region search (one object a
step). The runtime checks each step's lanes and offsets at init.
"""
from __future__ import annotations

import bisect

from .fixed import interp

# at most 1,024 steps (20 KiB of flash): the obstacle class of MARMOT fits,
# and a 64 KiB image keeps room for the rest
MAP_STEPS = 1024
SRC_CLEARANCE, SRC_DISTANCE, SRC_HEADING = 0, 1, 2
HEADING_TURN = 360 * 16
STEP_START = 0x8000
U32 = 0xFFFFFFFF


def _source_range(var):
    """The values the runtime's source_value gives for var (clamped or
    normalised), [lo, hi]; lo > hi when the clamp gives one value."""
    lo, hi = var["min"], var["max"]
    if var["source"] == SRC_HEADING:
        return 0, HEADING_TURN - 1
    if var["source"] == SRC_CLEARANCE and lo < 0:
        lo = 0
    return lo, hi


def _axis_range(cls, var, is_a):
    """The values an axis's variable can take for a listed object, inside
    the domain, where a step's open inside starts below max; None if none."""
    lo, hi = _source_range(var)
    if is_a and var["source"] in (SRC_CLEARANCE, SRC_DISTANCE):
        lo, hi = max(lo, cls["gate_lo"]), min(hi, cls["gate_hi"])
    lo, hi = max(lo, var["min"]), min(hi, var["max"] - 1)
    return (lo, hi) if lo <= hi else None


def _region(knots, x):
    """rb_fuzzify.c region_in: 2 * (knots <= x), minus 1 on a knot."""
    n = bisect.bisect_right(knots, x)
    return 2 * n - (1 if n > 0 and knots[n - 1] == x else 0)


def _axis_steps(t, cls, v, first_rset, is_a, scale):
    """(step_lo, [step dicts]) for one variable of a 2x2 class, or None
    when the variable cannot have them: a step of one raw unit has no
    inside, one above 2^16 would overflow a lane, a knot inside a step
    would change its region sets, and every read must stay in the tables."""
    var = t.invars[v]
    s = var["shift"]
    rng = _axis_range(cls, var, is_a)
    if rng is None or s < 1 or s > 16:
        return None
    lo, hi = rng
    mask = (1 << s) - 1
    first = (lo - var["min"]) & ~mask
    n = ((hi - var["min"] - first) >> s) + 1
    knots = t.knots[var["first_knot"]:var["first_knot"] + var["n_knots"]]
    for k in knots:
        kk = k - var["min"]
        if first < kk < first + (n << s) and kk & mask:
            return None
    step_lo = var["min"] + first
    pts = t.points

    def sets_at(x):
        r = _region(knots, x)
        return t.rsets[first_rset + 2 * r:first_rset + 2 * r + 2]

    def degree(e, g, f):
        p = e["base"] + g * e["mul"]
        return interp(pts[p], pts[p + e["mul"]], f, s)

    steps = []
    for g in range(n):
        x = step_lo + (g << s) + 1
        e, et = sets_at(x), sets_at(x - 1)  # inside the step, and at its first value
        tg = (x - var["min"]) >> s
        for r in e + et:
            at = r["base"] + tg * r["mul"]
            if at < 0 or at + r["mul"] >= len(pts):
                return None
        k, d = [], []
        for r in e:
            p0, p1 = pts[r["base"] + tg * r["mul"]], pts[r["base"] + tg * r["mul"] + r["mul"]]
            if p1 >= p0:  # p0 + floor((p1 - p0) f / 2^s)
                k.append((p0 << s) << (16 - s))
                d.append(((p1 - p0) << (16 - s)) & U32)
            else:  # p0 - floor(m f / 2^s) == p1 + ceil(m (2^s - f) / 2^s), m = p0 - p1
                k.append(((p0 << s) + mask) << (16 - s))
                d.append((-((p0 - p1) << (16 - s))) & U32)
        slots = [r["slot"] * scale for r in e]
        if max(slots) >= STEP_START:
            return None
        # At the step's first value (f = 0) the entry gives its sets' table
        # values there. Where that value is a knot its region may list
        # other sets; the entry still holds when both give the same sets
        # above 0 with the same degrees (a set at 0 adds nothing to any
        # cell, and an object ORs into each cell once, in any order).
        de = [kk >> 16 for kk in k]
        dt = [degree(r, tg, 0) for r in et]
        same = True
        for i in range(2):
            in_e = any(de[j] == dt[i] and e[j]["slot"] == et[i]["slot"] for j in range(2))
            in_t = any(dt[j] == de[i] and et[j]["slot"] == e[i]["slot"] for j in range(2))
            same &= (dt[i] == 0 or in_e) and (de[i] == 0 or in_t)
        # the lanes must give what the region sets give at every f
        if any([((k[i] + d[i] * f) & U32) >> 16 for i in range(2)] != [degree(r, tg, f) for r in e]
               for f in (1, mask)):
            return None
        steps.append(dict(k=k, d=d, at=slots[0] | slots[1] << 16 | (STEP_START if same else 0)))
    return step_lo, steps


def lower_steps(t, budget: int | None = None) -> None:
    """Give each fast 2x2 grid class of t its table steps (t.steps, and
    the class's step fields) while both of its variables fit in budget
    (MAP_STEPS; the tests set it to 0 for tables without steps)."""
    budget = MAP_STEPS if budget is None else budget
    for cls in t.classes:
        cls.update(step_lo_a=0, step_lo_b=0, first_step_a=0, n_steps_a=0, first_step_b=0, n_steps_b=0)
        if cls["map"] != 1 or cls["var_b"] == 0xFF or not cls["fast"] or cls["k_a"] != 2 or cls["k_b"] != 2:
            continue
        stride = t.invars[cls["var_b"]]["n_mfs"] + 2
        a = _axis_steps(t, cls, cls["var_a"], cls["first_rset_a"], True, stride)
        b = _axis_steps(t, cls, cls["var_b"], cls["first_rset_b"], False, 1)
        if a is None or b is None or len(t.steps) + len(a[1]) + len(b[1]) > budget:
            continue
        cls.update(step_lo_a=a[0], first_step_a=len(t.steps), n_steps_a=len(a[1]))
        t.steps.extend(a[1])
        cls.update(step_lo_b=b[0], first_step_b=len(t.steps), n_steps_b=len(b[1]))
        t.steps.extend(b[1])
