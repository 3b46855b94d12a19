"""The navigation candidate (knowledge/candidates/marmot-nav, issue 15) does
every shipped MARMOT scenario's task without a contact, with the safety
envelope on and with it off (the knowledge alone): the condition of issue
15 part 2 ("keep the shipped scenarios reaching their targets") that a
default base must meet.

`survive-crossing` is the hard one: obstacles cross the spot where MARMOT
waits at the target, and without the candidate's `dodge` behaviour the
target's `stop` held it there until O3 ran into it (loop 685).

The base is bound at run time (`--kb FILE.rbk`), the same bits as a
robutt-sim built with it (tests/kbimage/test_sim_kb.py).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from lxml import etree

from conftest import ROOT, run

CANDIDATE = ROOT / "knowledge" / "candidates" / "marmot-nav"
# follow-person needs a base with a person class (knowledge/follower)
SCENARIOS = sorted(p for p in (ROOT / "host_sim" / "scenarios").glob("*.xml") if p.stem != "follow-person")
DONE = {"reach": "reached", "survive": "survived"}


@pytest.fixture(scope="module")
def image(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("nav") / "nav.rbk"
    res = run([sys.executable, "-m", "robutt_gen", "pack", CANDIDATE, "-o", out])
    assert res.returncode == 0, res.stderr
    return out


@pytest.mark.parametrize("envelope", ["on", "off"])
@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
def test_candidate_does_the_task_without_contact(sim, image, scenario, envelope, tmp_path):
    res = tmp_path / "result.json"
    out = run([sim, "run", scenario, "--kb", image, "--envelope", envelope, "--result", res, "--quiet"])
    assert out.returncode == 0, out.stderr
    r = json.loads(res.read_text())
    assert r["kb"] == "marmot_nav"
    goal = etree.parse(str(scenario)).find("goal")
    task = "reach" if goal is None else goal.get("task", "reach")
    assert r["outcome"] == DONE[task], (r["outcome"], r["hit"], r["loops"])
    assert r["min_clearance_mm"] is None or r["min_clearance_mm"] >= 0.0
