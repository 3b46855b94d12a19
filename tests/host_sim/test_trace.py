"""The explanation trace of the host build: every rule that fired, where it
is written in rules.xml, and how strongly (RB_CFG_TRACE=1 in robutt-sim)."""
from __future__ import annotations

import re

from lxml import etree

from conftest import ROOT, run

from robutt_gen import reference
from robutt_gen.diag import Diagnostics
from robutt_gen import pipeline


def test_fired_rules_point_at_their_rule_and_match_the_reference(sim, kb, tmp_path):
    env = tmp_path / "env.xml"
    env.write_text('<?xml version="1.0"?>\n<object>\n'
                   '  <target><name>T1</name><distance>3000</distance><heading>20</heading><radius>5</radius></target>\n'
                   '  <obstacle><name>O1</name><distance>800</distance><heading>10</heading><radius>100</radius></obstacle>\n'
                   '</object>\n')
    res = run([sim, "replay", env, "--out", "-"])
    assert res.returncode == 0, res.stderr
    (out,) = etree.fromstring(res.stdout.encode())  # <outputs> holding the one step
    fired = out.findall("fired")
    assert fired, "no rule reported as fired"
    model, _robot, _fp = pipeline.load(kb, Diagnostics())
    ref = reference.Evaluator(model).evaluate([
        reference.Obj("target", 3000, 20, 5), reference.Obj("obstacle", 800, 10, 100)])
    rules_xml = (kb / "rules.xml").read_text().splitlines()
    seen = set()
    rule_lines = [i + 1 for i, text in enumerate(rules_xml) if text.strip() == "<rule>"]
    for f in fired:
        n = int(f.get("rule"))  # 1-based: the n-th <rule> of rules.xml
        seen.add(n)
        name, line = re.fullmatch(r"(.+):(\d+)", f.get("at")).groups()
        assert name == "rules.xml"
        assert rules_xml[int(line) - 1].strip() == "<rule>", f"rule {n} points at '{rules_xml[int(line) - 1]}'"
        assert rule_lines[n - 1] == int(line), f"rule {n} is not the {n}-th <rule> of rules.xml"
        # the same strength as the float reference, within Q15 rounding
        assert abs(float(f.get("strength")) - ref.rule_strength[n - 1]) < 1e-3
    # and every rule the reference sees firing is reported
    assert seen == {i + 1 for i, w in enumerate(ref.rule_strength) if w > 1e-4}
