"""The default MARMOT (knowledge/marmot, issue 15) does every shipped MARMOT
scenario's task without a contact with the safety envelope off too: the
knowledge alone (test_host_sim.py runs them with the envelope on, the
default). Issue 15 part 2: "keep the shipped scenarios reaching their
targets".

`survive-crossing` is the hard one: obstacles cross the spot where MARMOT
waits at the target; without `dodge` (docs/navigation.md, *Round 6*) the
target's `stop` held it there until O3 ran into it (loop 685).
"""
from __future__ import annotations

import csv
import json

import pytest

from conftest import DONE, ROOT, run, task_of

# follow-person needs a base with a person class (knowledge/follower)
SCENARIOS = sorted(p for p in (ROOT / "host_sim" / "scenarios").glob("*.xml") if p.stem != "follow-person")


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
def test_knowledge_alone_does_the_task_without_contact(sim, scenario, tmp_path):
    res = tmp_path / "result.json"
    out = run([sim, "run", scenario, "--envelope", "off", "--result", res, "--quiet"])
    assert out.returncode == 0, out.stderr
    r = json.loads(res.read_text())
    assert r["kb"] == "marmot" and r["envelope"] is False
    assert r["outcome"] == DONE[task_of(scenario)], (r["outcome"], r["hit"], r["loops"])
    assert r["min_clearance_mm"] is None or r["min_clearance_mm"] >= 0.0


@pytest.mark.parametrize("envelope", ["on", "off"])
def test_u_trap_is_a_local_minimum(sim, envelope, tmp_path):
    """knowledge/marmot/trap-u.xml, a cup of posts across the way to the
    target (docs/navigation.md, *Local minima*): reactive knowledge cannot
    get out, so the run times out (exit 4), and it never touches a post."""
    res = tmp_path / "result.json"
    out = run([sim, "run", ROOT / "knowledge" / "marmot" / "trap-u.xml", "--envelope", envelope,
               "--result", res, "--quiet"])
    r = json.loads(res.read_text())
    assert (out.returncode, r["outcome"]) == (4, "timeout"), (r["outcome"], r["hit"], r["loops"])
    assert r["min_clearance_mm"] >= 0.0


def reached_traced(sim, scenario, envelope, tmp_path):
    """Run knowledge/marmot/SCENARIO: it reaches its target with no unsure
    (defaulted) step; its result JSON and its trace rows."""
    res, trace = tmp_path / "result.json", tmp_path / "trace.csv"
    out = run([sim, "run", ROOT / "knowledge" / "marmot" / scenario, "--envelope", envelope,
               "--result", res, "--trace", trace, "--quiet"])
    r = json.loads(res.read_text())
    assert (out.returncode, r["outcome"]) == (0, "reached"), (r["outcome"], r["hit"], r["loops"])
    rows = list(csv.DictReader(trace.open()))
    assert not any(t["status"] == "defaulted" for t in rows)
    return r, rows


@pytest.mark.parametrize("envelope", ["on", "off"])
def test_squeezed_between_two_posts_marmot_slides_through(sim, envelope, tmp_path):
    """knowledge/marmot/squeeze.xml: two posts with a gap 77 mm wider than
    MARMOT. In the gap both are about 27 mm from its rim, every direction
    within 90 degrees of either is blocked and each push runs into the other
    post: before keep_clear's slide (docs/navigation.md, *Round 7*) no rule
    fired there and MARMOT stood, unsure, until the time-out (loop 490 on).
    It slides along the pair and reaches the target, never nearer a post
    than in the gap."""
    r, rows = reached_traced(sim, "squeeze.xml", envelope, tmp_path)
    assert r["min_clearance_mm"] >= 25.0
    # it did get squeezed: keep_clear fully triggered (an obstacle about to touch) on the way
    assert max(float(t["keep_clear"]) for t in rows) == 1.0


@pytest.mark.parametrize("envelope", ["on", "off"])
def test_every_way_blocked_marmot_backs_off_and_gets_round(sim, envelope, tmp_path):
    """knowledge/marmot/blocked-ahead.xml: a post in line with the target,
    two more 600 mm off either side. About 110 mm from the middle post's rim
    every candidate's way is blocked, and keep_clear weighs under
    min_activation: before back_off (docs/navigation.md, *Round 8*) every
    step from loop 527 on defaulted and MARMOT stood there until the
    time-out (3,000 loops). It backs off, gets round and reaches the target,
    and no step is unsure."""
    r, rows = reached_traced(sim, "blocked-ahead.xml", envelope, tmp_path)
    assert r["min_clearance_mm"] >= 20.0
    # it did get there: every candidate blocked (back_off over half triggered) on the way
    assert max(float(t["back_off"]) for t in rows) > 0.5
