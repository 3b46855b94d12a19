"""Outputs other tools can read (issue 22, part 3; docs/output-format.md):
`--out -` is one well-formed XML document, `--format jsonl` is JSON Lines,
robutt_gen.outread reads every form alike, `--explain` names the map cells
and the object behind each and gives each rule's alpha, and rule numbers
are 1-based in robutt-sim and robutt-gen eval alike."""
from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET

import pytest

from conftest import HERE, ROOT, gen, run

from robutt_gen import outread

PAPER = ROOT / "knowledge" / "marmot_paper"  # the paper's MARMOT, of Table I
TABLE1 = HERE / "replay" / "table1.xml"
MIXED = HERE / "corpus" / "env" / "recording_mixed.xml"  # ok, bad, ok
SCENARIO = ROOT / "host_sim" / "scenarios" / "paper-T50-0.01.xml"
DOC = ROOT / "docs" / "output-format.md"


def sim_out(sim, *args):
    return run([sim, *args, "--quiet"])


def test_out_dash_is_one_well_formed_document(sim):
    """Three steps, one of them a safe stop: before, three documents one
    after the other, which no XML parser reads (junk after the first)."""
    r = sim_out(sim, "replay", MIXED, "--out", "-")
    assert r.returncode == 2, r.stderr
    root = ET.fromstring(r.stdout)  # the standard library's parser, not only lxml
    assert root.tag == "outputs"
    header = (ROOT / "build" / "gen" / "robutt_kb.h").read_text()
    assert root.get("fingerprint") == re.search(r'RB_KB_FINGERPRINT "([0-9a-f]+)"', header).group(1)
    assert root.get("kb") == re.search(r'RB_KB_NAME "(\w+)"', header).group(1)
    assert [o.tag for o in root] == ["output"] * 3
    assert [o.get("step") for o in root] == ["0", "1", "2"]
    assert [o.findtext("status") for o in root] == ["ok", "stop", "ok"]
    assert r.stdout.count("<?xml") == 1


def test_a_run_with_out_dash_is_one_document_too(sim):
    r = sim_out(sim, "run", SCENARIO, "--timeout-loops", "5", "--out", "-")
    assert r.returncode == 4, r.stderr  # a timeout: 5 loops do not reach the target
    root = ET.fromstring(r.stdout)
    assert [int(o.get("step")) for o in root] == [0, 1, 2, 3, 4]


def test_jsonl_is_one_object_a_line(sim):
    r = sim_out(sim, "replay", MIXED, "--out", "-", "--format", "jsonl")
    assert r.returncode == 2, r.stderr
    lines = r.stdout.splitlines()
    steps = [json.loads(line) for line in lines]
    assert [s["step"] for s in steps] == [0, 1, 2]
    assert [s["status"] for s in steps] == ["ok", "stop", "ok"]
    assert steps[1]["reason"] == "input error"
    assert steps[1]["outputs"]["speed"] == 0.0
    assert [w["value"] for w in steps[1]["wheels"]] == [0, 0, 0]
    assert [w["node"] for w in steps[0]["wheels"]] == [1, 2, 3]


@pytest.fixture(scope="module")
def four_forms(sim, tmp_path_factory):
    """One run with obstacles, written in every form, explained."""
    d = tmp_path_factory.mktemp("forms")
    base = ["run", SCENARIO, "--timeout-loops", "60", "--explain", "--quiet"]
    forms = {}
    r = run([sim, *base, "--out", "-"])
    assert r.returncode == 4, r.stderr
    forms["xml stdout"] = outread.parse_text(r.stdout)
    r = run([sim, *base, "--out", "-", "--format", "jsonl"])
    forms["jsonl stdout"] = outread.parse_text(r.stdout)
    run([sim, *base, "--out", d / "xml"])
    forms["xml folder"] = outread.read(d / "xml")
    run([sim, *base, "--out", d / "json", "--format", "jsonl"])
    forms["json folder"] = outread.read(d / "json")
    assert sorted(p.name for p in (d / "json").iterdir())[:2] == ["step-000000.json", "step-000001.json"]
    return forms


def test_the_reader_gives_the_same_steps_from_every_form(four_forms):
    first = four_forms["xml stdout"]
    assert len(first) == 60
    for name, steps in four_forms.items():
        assert steps == first, f"{name} differs from the XML on stdout"
        # and the same types: JSON numbers carry the XML's decimals
        for s in steps:
            assert isinstance(s["t"], float) and isinstance(s["step"], int), name
            assert all(isinstance(v, float) for v in s["outputs"].values()), name
            assert all(isinstance(c["degree"], float) and isinstance(c["object"], int) for c in s["cells"]), name


def test_every_key_of_a_step_is_documented(four_forms):
    """docs/output-format.md's field table names every key the tool writes."""
    text = DOC.read_text()
    documented = set(re.findall(r"^\| `(\w+)` \|", text, re.M))
    keys = set()
    for s in four_forms["jsonl stdout"]:
        keys |= set(s)
    assert keys <= documented, f"undocumented: {sorted(keys - documented)}"
    inner = {"wheels": {"index", "node", "value"}, "behaviours": {"name", "activation", "active"},
             "cells": {"class", "sets", "degree", "object", "name"}, "fired": {"rule", "at", "strength", "alpha"}}
    for s in four_forms["jsonl stdout"]:
        for key, want in inner.items():
            for item in s[key]:
                assert set(item) == want, (key, item)
                for k in want:  # each inner key is named in its row
                    assert f'"{k}"' in text, k


def test_explained_alpha_is_the_strength_after_desirability(four_forms, kb):
    """alpha is the strength after the desirability D = weight x trigger
    degree: strength x D where the base scales (desirability="scale", the
    paper's MARMOT), min(strength, D) where it clips (the default MARMOT),
    within the Q15 rounding of two products."""
    from robutt_gen import pipeline
    from robutt_gen.diag import Diagnostics
    model = pipeline.load(kb, Diagnostics())[0]
    beh_of = [b for b in model.behaviours for _ in b.rules]
    after = (lambda s, d: s * d) if model.desirability == "scale" else min
    n = 0
    for s in four_forms["jsonl stdout"]:
        act = {b["name"]: b["activation"] for b in s["behaviours"]}
        for f in s["fired"]:
            b = beh_of[f["rule"] - 1]
            assert f["alpha"] == pytest.approx(after(f["strength"], b.weight * act[b.name]), abs=1e-4), (s["step"], f)
            n += f["alpha"] < f["strength"] - 1e-3
    assert n > 0, "no rule was scaled down: the check means nothing"


def test_explained_cells_name_an_object_of_their_class(four_forms):
    cls = {}
    for line in SCENARIO.read_text().splitlines():
        m = re.search(r'<(\w+) name="(\w+)"', line)
        if m:
            cls[m.group(2)] = m.group(1)
    seen = 0
    for s in four_forms["xml stdout"]:
        for c in s["cells"]:
            assert c["degree"] > 0
            if c["name"] in cls:
                assert cls[c["name"]] == c["class"], c
                seen += 1
    assert seen > 0


def test_explain_matches_the_reference_and_numbers_rules_alike(sim):
    """robutt-sim --explain against robutt-gen eval --explain on Table I,
    with the paper's MARMOT (the base of the paper's table, bound by --kb):
    the same cells, the same objects, the same rule numbers and lines; the
    degrees within Q15 rounding."""
    r = sim_out(sim, "replay", TABLE1, "--out", "-", "--explain", "--kb", PAPER)
    assert r.returncode == 0, r.stderr
    (got,) = outread.parse_text(r.stdout)
    e = gen("eval", PAPER, TABLE1, "--explain")
    assert e.returncode == 0, e.stderr
    (want,) = outread.parse_text(e.stdout)
    assert want["step"] is None and want["wheels"] == []
    key = lambda c: (c["class"], tuple(c["sets"]), c["object"], c["name"])  # noqa: E731
    assert [key(c) for c in got["cells"]] == [key(c) for c in want["cells"]]
    for g, w in zip(got["cells"], want["cells"]):
        assert g["degree"] == pytest.approx(w["degree"], abs=1e-3)
    assert [(f["rule"], f["at"]) for f in got["fired"]] == [(f["rule"], f["at"]) for f in want["fired"]]
    for g, w in zip(got["fired"], want["fired"]):
        assert g["strength"] == pytest.approx(w["strength"], abs=1e-3)
        assert g["alpha"] == pytest.approx(w["alpha"], abs=1e-3)
    # Table I by hand: both obstacles are fully close (clearances 225.5 and
    # 125.5 mm); O1 lies at 3 deg, nearly ahead, O2 at 40 deg: "close N"
    # is O1's (object 2 of the snapshot), "close NE" O2's (object 3)
    close_n = next(c for c in got["cells"] if c["class"] == "obstacle" and c["sets"] == ["close", "N"])
    assert (close_n["object"], close_n["name"]) == (2, "O1")
    close_ne = next(c for c in got["cells"] if c["class"] == "obstacle" and c["sets"] == ["close", "NE"])
    assert (close_ne["object"], close_ne["name"]) == (3, "O2")


def test_without_explain_there_are_no_cells_and_no_alpha(sim):
    r = sim_out(sim, "replay", TABLE1, "--out", "-", "--format", "jsonl")
    (s,) = outread.parse_text(r.stdout)
    assert "cells" not in s and s["fired"] and all("alpha" not in f for f in s["fired"])


def test_object_names_are_escaped(sim, tmp_path):
    env = tmp_path / "env.xml"
    env.write_text('<?xml version="1.0"?>\n<object>\n'
                   '  <obstacle><name>a&amp;b"&lt;</name><distance>400</distance><heading>0</heading>'
                   '<radius>100</radius></obstacle>\n'
                   '  <target><name>T</name><distance>3000</distance><heading>0</heading></target>\n</object>\n')
    for fmt in ("xml", "jsonl"):
        r = sim_out(sim, "replay", env, "--out", "-", "--explain", "--format", fmt)
        assert r.returncode == 0, r.stderr
        (s,) = outread.parse_text(r.stdout)
        assert 'a&b"<' in {c["name"] for c in s["cells"]}, fmt


@pytest.mark.parametrize("args,msg", [
    (["--format", "yaml", "--out", "-"], "robutt-sim: error: --format: 'yaml' is neither xml nor jsonl\n"),
    (["--format", "jsonl"], "robutt-sim: error: --format shapes the step outputs: it needs --out DIR or --out -\n"),
    (["--explain"], "robutt-sim: error: --explain shapes the step outputs: it needs --out DIR or --out -\n"),
])
def test_bad_output_options_are_usage_errors(sim, args, msg):
    r = run([sim, "replay", TABLE1, *args, "--quiet"])
    assert r.returncode == 1
    assert r.stderr == msg
    assert r.stdout == ""
