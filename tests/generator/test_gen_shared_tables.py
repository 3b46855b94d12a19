"""Sets of the same shape share one lookup table (table format 4): every
set's n entries from its offset are still its own table, entry for entry,
and no table is stored twice. On a base whose cones are a few shapes turned
to twelve directions (knowledge/marmot, the default) the tables shrink to
a fraction; the runtime cannot tell (the region sets' reads are checked
value by value in test_gen_fast_tables.py, the bits in test-engine)."""
from __future__ import annotations

import pytest

from genlib import MARMOT, ROOT
from robutt_gen import compile as lower_mod
from robutt_gen import pipeline
from robutt_gen.diag import Diagnostics

NAV = ROOT / "knowledge" / "marmot"  # MARMOT = genlib's, the paper's


def _lowered(kb_dir):
    kb, _robot, fp = pipeline.load(kb_dir, Diagnostics())
    return kb, lower_mod.lower(kb, fp)


def _own_table(kb, t, m):
    """the entries set m would have had in a table of its own"""
    var = kb.inputs[m["var"]]
    s = next(s for s in var.sets if f"{var.name}.{s.name}" == m["name"])
    step = 1 << t.invars[m["var"]]["shift"]
    return [lower_mod.q15(lower_mod._mu_raw(s, m["lo"] + i * step)) for i in range(m["n"])]


@pytest.mark.parametrize("kb_dir", [MARMOT, NAV], ids=["marmot_paper", "marmot"])
def test_every_set_reads_its_own_entries(kb_dir):
    kb, t = _lowered(kb_dir)
    for m in t.mfs:
        assert t.points[m["offset"]:m["offset"] + m["n"]] == _own_table(kb, t, m), m["name"]


@pytest.mark.parametrize("kb_dir", [MARMOT, NAV], ids=["marmot_paper", "marmot"])
def test_no_table_is_stored_twice(kb_dir):
    _kb, t = _lowered(kb_dir)
    seen = {}
    for m in t.mfs:
        key = tuple(t.points[m["offset"]:m["offset"] + m["n"]])
        assert seen.setdefault(key, m["offset"]) == m["offset"], m["name"]


def test_turned_cones_share():
    """The default MARMOT: 12 cones of each of 4 widths, written as a trapeze where
    the cone does not cross north and as an untrapeze where it does, so at
    most 2 tables per width; 12 target sectors of 2 forms likewise."""
    _kb, t = _lowered(NAV)
    heading = [m for m in t.mfs if m["name"].startswith("heading.")]
    cones = [m for m in heading if m["name"].rsplit("_", 1)[-1].isdigit()]
    assert len(cones) == 48
    assert len({m["offset"] for m in cones}) <= 8
    stored = sum(m["n"] for m in {m["offset"]: m for m in t.mfs}.values())
    assert stored < sum(m["n"] for m in t.mfs) / 3
