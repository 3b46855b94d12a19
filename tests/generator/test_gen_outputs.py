"""`robutt-gen eval` prints the fired rules as robutt-sim does (1-based
rule numbers, rules.xml:LINE) and, with --explain, the map cells and each
rule's alpha (docs/output-format.md); robutt_gen.outread refuses what is
not a step output. Values by hand on bases/small (test_gen_eval.py lists
its sets): close = trapeze(0,0,100,300), far = trapeze(100,300,1000,1000),
heading N = untrapeze(0,45,315,360), NE and NW triangles of half-width 45;
seek (no trigger, weight 0.5), avoid (trigger obstacle close, weight 1);
desirability scale."""
from __future__ import annotations

import contextlib
import io

import pytest

from genlib import SMALL, variant
from robutt_gen import cli, outread


def env_xml(objs) -> str:
    """[(cls, distance, heading, radius[, name])] in Table I form; no name, no <name>."""
    lines = ['<?xml version="1.0"?>', "<object>"]
    for cls, dist, head, rad, *name in objs:
        named = f"<name>{name[0]}</name>" if name else ""
        lines.append(f"  <{cls}>{named}<distance>{dist}</distance><heading>{head}</heading>"
                     f"<radius>{rad}</radius></{cls}>")
    return "\n".join(lines + ["</object>"]) + "\n"


def eval_steps(tmp_path, objs, *extra, kb=SMALL):
    env = tmp_path / "env.xml"
    env.write_text(env_xml(objs))
    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        rc = cli.main(["eval", str(kb), str(env), *extra])
    assert rc == 0, err.getvalue()
    (step,) = outread.parse_text(buf.getvalue())
    return step, buf.getvalue()


# target at 500 mm, 22.5 deg: far 1, N 0.5, NE 0.5. O1 at 200 mm, 0 deg:
# close 0.5, N 1. O2 at 150 mm, 337.5 deg: close 0.75, N 0.5, NW 0.5.
OBJS = [("target", 500, 22.5, 0), ("obstacle", 200, 0, 0), ("obstacle", 150, 337.5, 0)]


def test_eval_prints_the_fired_rules_numbered_from_1(tmp_path):
    s, _ = eval_steps(tmp_path, OBJS)
    rules = (SMALL / "rules.xml").read_text().splitlines()
    lines = [i + 1 for i, t in enumerate(rules) if t.strip().startswith("<rule>")]
    # seek: rule 1 far&N = min(1, 0.5), rule 2 far&NE = 0.5; avoid (close
    # 0.75 >= 0.5): rule 8 close&N = max(min(.5, 1), min(.75, .5)) = 0.5,
    # rule 9 close&NW = max(0, min(.75, .5)) = 0.5
    assert [(f["rule"], f["strength"]) for f in s["fired"]] == [(1, 0.5), (2, 0.5), (8, 0.5), (9, 0.5)]
    assert [f["at"] for f in s["fired"]] == [f"rules.xml:{lines[n - 1]}" for n in (1, 2, 8, 9)]
    assert all("alpha" not in f for f in s["fired"]) and "cells" not in s


def test_eval_explain_gives_cells_with_their_objects_and_alphas(tmp_path):
    s, text = eval_steps(tmp_path, [o + (n,) for o, n in zip(OBJS, ("T", "O1", "O2"))], "--explain")
    # alpha = strength x desirability: seek 0.5 x 1, avoid 1 x 0.75
    assert [(f["rule"], f["alpha"]) for f in s["fired"]] == [(1, 0.25), (2, 0.25), (8, 0.375), (9, 0.375)]
    cells = [(c["class"], c["sets"], c["degree"], c["object"], c["name"]) for c in s["cells"]]
    assert cells == [
        ("target", ["far", "N"], 0.5, 1, "T"),
        ("target", ["far", "NE"], 0.5, 1, "T"),
        ("obstacle", ["close"], 0.75, 3, "O2"),        # avoid's trigger: O2 is the closer
        ("obstacle", ["close", "N"], 0.5, 2, "O1"),    # 0.5 from both: the first
        ("obstacle", ["close", "NW"], 0.5, 3, "O2"),
    ]
    assert '<cell class="obstacle" sets="close NW" degree="0.500000" object="3" name="O2"/>' in text


@pytest.mark.parametrize("form,alphas", [
    # target 500 mm dead ahead: rule 1 far&N = 1, seek D = 0.5; obstacle
    # 150 mm dead ahead: avoid's trigger close = 0.75 = D, rule 8 close&N =
    # min(0.75, 1) = 0.75. scale: 1 x 0.5, 0.75 x 0.75; clip: the smaller
    ("scale", [(1, 1.0, 0.5), (8, 0.75, 0.5625)]),
    ("clip", [(1, 1.0, 0.5), (8, 0.75, 0.75)]),
])
def test_eval_explain_alpha_follows_the_desirability_form(tmp_path, form, alphas):
    kb = variant(tmp_path, form, subs=[("rules.xml", 'desirability="scale"', f'desirability="{form}"')])
    s, _ = eval_steps(tmp_path, [("target", 500, 0, 0), ("obstacle", 150, 0, 0)], "--explain", kb=kb)
    assert [(f["rule"], f["strength"], f["alpha"]) for f in s["fired"]] == alphas


def test_eval_explain_without_names_leaves_name_out(tmp_path):
    s, text = eval_steps(tmp_path, OBJS, "--explain")
    assert all(c["name"] is None for c in s["cells"])
    assert "name=" not in text.split("<cells>")[1]


@pytest.mark.parametrize("text,msg", [
    ('<?xml version="1.0"?>\n<!DOCTYPE outputs [<!ENTITY x "1">]>\n<outputs/>\n',
     "f.xml:2: error: DOCTYPE is not allowed: step outputs never use DTDs or entities"),
    ('<?xml version="1.0"?>\n<outputs>\n<output step="0">\n', "f.xml:4: error: not well-formed XML: "),
    ('<?xml version="1.0"?>\n<object/>\n', "f.xml:2: error: root element is <object>; an output has <outputs> or <output>"),
    ('<outputs><output step="x"/></outputs>', "f.xml:1: error: <output step=\"x\">: not a number"),
    ('<outputs><output><speed>fast</speed></output></outputs>', "f.xml:1: error: <speed>: 'fast' is not a number"),
    ('<outputs><scenario/></outputs>', "f.xml:1: error: <scenario> is not a step's <output>"),
    ('{"outputs": {}}\n{"step": 1\n', "f.xml:2: error: not a JSON object: "),
    ('{"outputs": {}}\n[1]\n', 'f.xml:2: error: not a step: a JSON Lines step is an object with "outputs"'),
    ("speed=1\n", "f.xml:1: error: neither XML nor JSON Lines"),
])
def test_the_reader_refuses_what_is_not_a_step_output(tmp_path, text, msg):
    f = tmp_path / "f.xml"
    f.write_text(text)
    with pytest.raises(outread.OutputReadError) as exc:
        outread.read(f)
    assert str(exc.value).replace(str(tmp_path) + "/", "").startswith(msg)


def test_the_reader_of_a_missing_file(tmp_path):
    with pytest.raises(outread.OutputReadError, match=r"nope.xml: error: cannot read file: No such file"):
        outread.read(tmp_path / "nope.xml")
