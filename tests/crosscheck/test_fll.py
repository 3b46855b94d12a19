"""robutt-gen export-fll: the mapping's pieces, by hand-computed cases
(the numeric agreement is crosscheck.cpp's job)."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from robutt_gen import fll, pipeline
from robutt_gen.diag import Diagnostics

ROOT = Path(__file__).resolve().parents[2]
MARMOT = ROOT / "knowledge" / "marmot_paper"  # the paper's MARMOT (its sets and behaviours by name)


def load(d):
    return pipeline.load(Path(d), Diagnostics())[0]


def leaf(v, t, neg=False):
    return ("leaf", v, t, neg)


def test_folding_is_exact_for_every_operator():
    a, b = leaf("x", "A"), leaf("y", "B")
    assert fll._fold(("and", [("const", 1), a])) == a            # x AND 1 = x
    assert fll._fold(("and", [("const", 0), a])) == ("const", 0)  # x AND 0 = 0
    assert fll._fold(("or", [("const", 0), a, b])) == ("or", [a, b])
    assert fll._fold(("or", [("const", 1), a])) == ("const", 1)
    assert fll._fold(("and", [a, ("and", [b, a])])) == ("and", [a, b, a])  # associativity flattens


def test_not_is_pushed_to_hedges_by_de_morgan():
    e = fll._negate(("and", [leaf("x", "A"), ("or", [leaf("y", "B"), leaf("z", "C", True)])]))
    assert e == ("or", [leaf("x", "A", True), ("and", [leaf("y", "B", True), leaf("z", "C")])])
    assert fll._render(e) == "x is not A or (y is not B and z is C)"


def test_one_rule_per_output_set_with_unbounded_sum():
    text = fll.export(load(MARMOT), behaviour="reach_target", objects="target=1,obstacle=0")
    rules = [ln for ln in text.splitlines() if ln.strip().startswith("rule:")]
    heads = [ln.split(" then ")[1] for ln in rules]
    assert len(heads) == len(set(heads)), "an output set is activated by more than one FLL rule"
    assert text.count("aggregation: UnboundedSum") == 3
    assert "implication: Minimum" in text and "conjunction: Minimum" in text
    # MARMOT's heading N is 1 - trapezoid(0, 45, 315, 360): exact as a Discrete term
    assert "term: N Discrete 0 1 45 0 315 0 360 1" in text
    assert "NOT EXPRESSIBLE: 'phy' is circular" in text


def test_object_maps_flatten_to_or_over_objects():
    text = fll.export(load(MARMOT), behaviour="avoid_obstacles", objects="target=1,obstacle=2")
    rule = next(ln for ln in text.splitlines() if "rule:" in ln)
    # a cell: one object's distance AND its heading, OR-ed over both obstacles
    assert re.search(r"\(obstacle1_distance is \w+ and obstacle1_heading is \w+\) or "
                     r"\(obstacle2_distance is \w+ and obstacle2_heading is \w+\)", rule)
    # no obstacle: every avoid rule is 0, so no rule is written
    empty = fll.export(load(MARMOT), behaviour="avoid_obstacles", objects="target=1,obstacle=0")
    assert not [ln for ln in empty.splitlines() if ln.strip().startswith("rule:")]


def test_refuses_what_one_rule_block_cannot_say(tmp_path):
    kb_dir = tmp_path / "kb"
    shutil.copytree(MARMOT, kb_dir)
    rules = (kb_dir / "rules.xml").read_text()
    # reach_target's rules NOT a target cell; min with probsum is not a dual pair,
    # and with two targets its cells OR with the KB's max, not the rules' probsum
    (kb_dir / "rules.xml").write_text(rules.replace('<behaviour name="reach_target"',
                                                    '<behaviour name="reach_target" tconorm="probsum"', 1))
    kb = load(kb_dir)
    with pytest.raises(fll.ExportError, match="disjunction"):
        fll.export(kb, behaviour="reach_target", objects="target=2,obstacle=0")
    with pytest.raises(fll.ExportError, match="different operators"):
        fll.export(kb, objects="target=1,obstacle=1")
    with pytest.raises(fll.ExportError, match="CLASS=COUNT"):
        fll.export(kb, objects="robot=1")


def test_circular_window_places_sets_whole():
    kb = load(MARMOT)
    phy = kb.output("phy")
    for w in (0.0, 180.0):
        for s, (a, b, c, d), cen in fll.placed_sets(phy, w):
            assert w - 180 < cen <= w + 180, (s.name, cen)
            assert a <= b <= c <= d
    n = {s.name: p for s, p, _c in fll.placed_sets(phy, 180.0)}["N"]
    assert n == (315, 360, 360, 405)  # N = 1 - trapezoid(0, 45, 315, 360), centred on 360
