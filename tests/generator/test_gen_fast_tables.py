"""The tables of format 2 that let the runtime skip its tests say exactly
what the plain tables say: the bucket of every value finds its region, a
grid class's gate only skips objects that add nothing (and no more than
needed), and reading a region's sets (rb_rset_t) gives, value by value,
the degree() of every set the class uses there. Checked for every raw value
of every variable of several bases, with the region search and the reads
done as firmware/src/rb_fuzzify.c does them."""
from __future__ import annotations

import bisect

import pytest

from genlib import MARMOT, ROOT, variant
from robutt_gen import compile as lower_mod
from robutt_gen import pipeline
from robutt_gen.diag import Diagnostics

INT32_MIN, INT32_MAX = -(1 << 31), (1 << 31) - 1
BASES = {
    "marmot": MARMOT,
    "product": ROOT / "tests" / "engine" / "bases" / "product",
    "stages": ROOT / "tests" / "engine" / "bases" / "stages",
    "wide": ROOT / "tests" / "engine" / "bases" / "wide",
}


def _tables(kb_dir):
    kb, robot, fp = pipeline.load(kb_dir, Diagnostics())
    return kb, pipeline.render_all(kb, robot, fp)[1]


def _reach_target_only(tmp_path):
    """MARMOT with only reach_target: its target class is then gated by
    distance, out to t_far's right shoulder."""
    rules = (MARMOT / "rules.xml").read_text()
    start = rules.index("  <!-- avoid_obstacles")
    end = rules.index("</behaviour>", start) + len("</behaviour>\n")
    return variant(tmp_path, "reach", MARMOT, files={"rules.xml": rules[:start] + rules[end:]})


def _region(t, var, x):
    """rb_fuzzify.c region_of(): bucket, fixed steps, sentinels."""
    k = t.knots
    first = var["first_knot"]
    lo = 0
    if x > var["min"]:
        b = (x - var["min"]) >> var["bucket_shift"]
        lo = t.buckets[var["first_bucket"] + min(b, var["last_bucket"])]
    for _ in range(var["bucket_knots"]):
        lo += int(k[first + lo] <= x)
    return 2 * lo - int(k[first + lo - 1] == x)


def _values(var):
    return range(var["min"], var["max"] + 1)


@pytest.mark.parametrize("name", sorted(BASES))
def test_buckets_find_every_region(name):
    _kb, t = _tables(BASES[name])
    for var in t.invars:
        knots = t.knots[var["first_knot"]:var["first_knot"] + var["n_knots"]]
        assert t.knots[var["first_knot"] - 1] == INT32_MIN and t.knots[var["first_knot"] + var["n_knots"]] == INT32_MAX
        for x in _values(var):
            i = bisect.bisect_right(knots, x)  # knots <= x
            want = 2 * i - 1 if i and knots[i - 1] == x else 2 * i
            assert _region(t, var, x) == want, f"{var['name']} at {x}"


def _classes(t):
    return [(ci, c) for ci, c in enumerate(t.classes) if c["map"] == lower_mod.MAP_GRID]


def _check_gates(t):
    checked = 0
    for _ci, c in _classes(t):
        var = t.invars[c["var_a"]]
        if (c["gate_lo"], c["gate_hi"]) == (INT32_MIN, INT32_MAX):
            continue
        live = [x for x in _values(var) if t.masks[var["first_mask"] + _region(t, var, x)] & c["uses"]]
        assert live, c["name"]
        # sound: nothing outside the gate; tight: both ends inside are live
        assert (min(live), max(live)) == (c["gate_lo"], c["gate_hi"]), c["name"]
        checked += 1
    return checked


def test_gates_skip_exactly_the_objects_that_add_nothing(tmp_path):
    _kb, t = _tables(MARMOT)
    obstacle = next(c for c in t.classes if c["name"] == "obstacle")
    # near ends at 1000 mm of clearance (16000 in Q4): beyond it, and below
    # 0, no obstacle set is above 0
    assert (obstacle["gate_lo"], obstacle["gate_hi"]) == (0, 15999)
    target = next(c for c in t.classes if c["name"] == "target")
    assert (target["gate_lo"], target["gate_hi"]) == (INT32_MIN, INT32_MAX)  # N ... NW alone need no distance
    assert _check_gates(t) == 1
    # with only reach_target, every target cell reads distance: gated, out
    # to t_far's shoulder at the domain's end (the obstacle class keeps the
    # trigger's cell, obstacle close, and its gate)
    _kb, t = _tables(_reach_target_only(tmp_path))
    target = next(c for c in t.classes if c["name"] == "target")
    assert (target["gate_lo"], target["gate_hi"]) == (0, 64000)
    assert _check_gates(t) == 2


@pytest.mark.parametrize("name", sorted(BASES))
def test_region_sets_read_what_degree_gives(name):
    _kb, t = _tables(BASES[name])
    fast = [(ci, c) for ci, c in _classes(t) if c["fast"]]
    assert fast, "no fast grid class in this base"
    for _ci, c in fast:
        for v, first, k in ((c["var_a"], c["first_rset_a"], c["k_a"]), (c["var_b"], c["first_rset_b"], c["k_b"])):
            if v == lower_mod.NO_VAR:
                continue
            var = t.invars[v]
            shift = var["shift"]
            pad = var["n_mfs"] + 1
            for x in _values(var):
                r = _region(t, var, x)
                off = x - var["min"]
                g, f = off >> shift, off & ((1 << shift) - 1)
                got = {}
                for e in t.rsets[first + r * k:first + (r + 1) * k]:
                    p0 = t.points[e["base"] + g * e["mul"]]
                    p1 = t.points[e["base"] + g * e["mul"] + e["mul"]]
                    d = lower_mod.interp(p0, p1, f, shift)
                    if e["slot"] == pad:
                        assert d == 0, f"{c['name']}.{var['name']} at {x}: padding reads {d}"
                    else:
                        got[e["mf"]] = d
                mask = t.masks[var["first_mask"] + r] & c["uses"]
                want = {m: lower_mod._c_degree(t, m, x) for m in range(64) if mask >> m & 1}
                assert got == want, f"{c['name']}.{var['name']} at {x}"

